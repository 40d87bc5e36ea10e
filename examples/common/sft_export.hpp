// Fine-tuning data from a teacher policy's decisions: each decision becomes one record whose prompt
// is exactly what LlmPolicy would send (llm/prompt.hpp, with the Bayesian posterior) and whose
// answer is the teacher's choice as the JSON reply the policy expects. Written in
// LLaMA-Factory's two formats, alpaca and sharegpt, with their dataset_info.json entries.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/llm/prompt.hpp"
#include "dynroute/llm/reply.hpp"
#include "dynroute/navigate/navigator.hpp"

namespace driver_kit {

class SftExport {
 public:
  // Adds one decision: the prompt from its context, the teacher's choice and a short reason.
  void add(const dynroute::navigate::DecisionRecord& r) {
    const std::vector<double> posterior = dynroute::decision::posteriors(
        dynroute::decision::BayesianPolicy{}.choose(r.context).scores);
    const dynroute::llm::LlmRequest request = dynroute::llm::build_request(r.context, posterior);
    const nlohmann::json answer = {{"choice", r.decision.chosen + 1},
                                   {"reason", reason(r.decision, request.max_reason_chars)}};
    records_.push_back({request.system, request.user, answer.dump()});
  }

  std::size_t size() const noexcept { return records_.size(); }

  // Writes DIR/NAME.alpaca.json, DIR/NAME.sharegpt.json and DIR/dataset_info.json (entries
  // "NAME_alpaca" and "NAME_sharegpt") for `path` = DIR/NAME.json.
  void write(const std::filesystem::path& path) const {
    const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
    const std::string name = path.stem().string();
    std::filesystem::create_directories(dir);
    nlohmann::json alpaca = nlohmann::json::array(), sharegpt = nlohmann::json::array();
    for (const Record& r : records_) {
      alpaca.push_back(
          {{"instruction", r.user}, {"input", ""}, {"output", r.answer}, {"system", r.system}});
      sharegpt.push_back(
          {{"conversations",
            {{{"from", "human"}, {"value", r.user}}, {{"from", "gpt"}, {"value", r.answer}}}},
           {"system", r.system}});
    }
    save(dir / (name + ".alpaca.json"), alpaca);
    save(dir / (name + ".sharegpt.json"), sharegpt);
    const nlohmann::json info = {
        {name + "_alpaca",
         {{"file_name", name + ".alpaca.json"},
          {"formatting", "alpaca"},
          {"columns",
           {{"prompt", "instruction"},
            {"query", "input"},
            {"response", "output"},
            {"system", "system"}}}}},
        {name + "_sharegpt",
         {{"file_name", name + ".sharegpt.json"},
          {"formatting", "sharegpt"},
          {"columns", {{"messages", "conversations"}, {"system", "system"}}},
          {"tags",
           {{"role_tag", "from"},
            {"content_tag", "value"},
            {"user_tag", "human"},
            {"assistant_tag", "gpt"}}}}}};
    save(dir / "dataset_info.json", info);
  }

 private:
  struct Record {
    std::string system, user, answer;
  };

  // "path2: path1 12.0 s slower; path3 2 more traffic lights", within the reply's limit.
  static std::string reason(const dynroute::decision::Decision& d, std::size_t limit) {
    std::string text = "path" + std::to_string(d.chosen + 1) + " (" + d.rationale.policy + ")";
    for (const auto& cf : d.rationale.rejected) {
      text += (&cf == &d.rationale.rejected.front() ? ": " : "; ");
      text += "path" + std::to_string(cf.candidate + 1) + " " + cf.reason;
    }
    return dynroute::llm::detail::printable(text, limit);
  }

  static void save(const std::filesystem::path& file, const nlohmann::json& value) {
    std::ofstream out(file);
    out << value.dump(1) << "\n";
    if (!out) throw dynroute::Error("cannot write " + file.string());
  }

  std::vector<Record> records_;
};

}  // namespace driver_kit
