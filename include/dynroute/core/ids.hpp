// Strong ids and arrays indexed by them. A NodeId cannot be passed where an ArcId belongs, and an
// attribute of arcs lives in an IdVector<ArcId, T> (an "array by id").
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace dynroute {

template <class Tag, class Rep = std::uint32_t>
class StrongId {
 public:
  using rep_type = Rep;
  static constexpr Rep invalid_value = std::numeric_limits<Rep>::max();

  constexpr StrongId() noexcept = default;  // the invalid id
  constexpr explicit StrongId(Rep value) noexcept : value_(value) {}

  static constexpr StrongId invalid() noexcept { return StrongId(); }
  constexpr Rep value() const noexcept { return value_; }
  constexpr std::size_t index() const noexcept { return static_cast<std::size_t>(value_); }
  constexpr bool valid() const noexcept { return value_ != invalid_value; }

  friend constexpr auto operator<=>(StrongId, StrongId) noexcept = default;

 private:
  Rep value_ = invalid_value;
};

// An id as error messages print it: its number, or "<invalid>".
template <class Tag, class Rep>
std::string to_string(StrongId<Tag, Rep> id) {
  return id.valid() ? std::to_string(id.value()) : std::string("<invalid>");
}

struct NodeTag {};
struct ArcTag {};
using NodeId = StrongId<NodeTag>;  // a node of a digraph
using ArcId = StrongId<ArcTag>;    // an arc of a digraph

// A contiguous range of ids [first, last), as returned by StaticDigraph::out_arcs.
template <class Id>
class IdRange {
 public:
  class iterator {
   public:
    using value_type = Id;
    using difference_type = std::ptrdiff_t;
    using iterator_category = std::forward_iterator_tag;
    constexpr iterator() noexcept = default;
    constexpr explicit iterator(typename Id::rep_type v) noexcept : v_(v) {}
    constexpr Id operator*() const noexcept { return Id(v_); }
    constexpr iterator& operator++() noexcept {
      ++v_;
      return *this;
    }
    constexpr iterator operator++(int) noexcept {
      iterator old = *this;
      ++v_;
      return old;
    }
    friend constexpr bool operator==(iterator, iterator) noexcept = default;

   private:
    typename Id::rep_type v_ = 0;
  };

  constexpr IdRange() noexcept = default;
  constexpr IdRange(typename Id::rep_type first, typename Id::rep_type last) noexcept
      : first_(first), last_(last) {}
  constexpr iterator begin() const noexcept { return iterator(first_); }
  constexpr iterator end() const noexcept { return iterator(last_); }
  constexpr std::size_t size() const noexcept { return last_ - first_; }
  constexpr bool empty() const noexcept { return first_ == last_; }

 private:
  typename Id::rep_type first_ = 0;
  typename Id::rep_type last_ = 0;
};

// std::vector indexed by a strong id. Also callable, so an IdVector<ArcId, W> is an arc metric.
template <class Id, class T>
class IdVector {
 public:
  using value_type = T;
  using id_type = Id;

  IdVector() = default;
  explicit IdVector(std::size_t n, const T& value = T()) : data_(n, value) {}
  explicit IdVector(std::vector<T> data) : data_(std::move(data)) {}

  T& operator[](Id id) noexcept { return data_[id.index()]; }
  const T& operator[](Id id) const noexcept { return data_[id.index()]; }
  const T& operator()(Id id) const noexcept { return data_[id.index()]; }

  std::size_t size() const noexcept { return data_.size(); }
  bool empty() const noexcept { return data_.empty(); }
  void assign(std::size_t n, const T& value) { data_.assign(n, value); }
  void resize(std::size_t n, const T& value = T()) { data_.resize(n, value); }
  void push_back(const T& value) { data_.push_back(value); }
  auto begin() noexcept { return data_.begin(); }
  auto end() noexcept { return data_.end(); }
  auto begin() const noexcept { return data_.begin(); }
  auto end() const noexcept { return data_.end(); }
  T* data() noexcept { return data_.data(); }
  const T* data() const noexcept { return data_.data(); }
  const std::vector<T>& vector() const noexcept { return data_; }
  std::vector<T>& vector() noexcept { return data_; }

 private:
  std::vector<T> data_;
};

template <class T>
using NodeArray = IdVector<NodeId, T>;
template <class T>
using ArcArray = IdVector<ArcId, T>;

}  // namespace dynroute

template <class Tag, class Rep>
struct std::hash<dynroute::StrongId<Tag, Rep>> {
  std::size_t operator()(dynroute::StrongId<Tag, Rep> id) const noexcept {
    return std::hash<Rep>{}(id.value());
  }
};
