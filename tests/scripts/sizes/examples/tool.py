"""A fixture of tests/scripts/check_sizes.py: a short Python function."""


def short():
    return 1
