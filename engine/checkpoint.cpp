#include "engine/checkpoint.hpp"

#include <limits>
#include <sstream>
#include <stdexcept>

namespace ppi {
namespace {

using nlohmann::json;

/// NaN is written as null (a rebuilt trial's reference spreads are not known).
double number_from(const json& j) { return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>(); }

MeanCi mean_ci_from(const json& j) { return {number_from(j.at("mean")), number_from(j.at("ci95")), j.at("n").get<int>()}; }

/// A statistic a checkpoint may lack (written before ppi recorded it) or hold as null (NaN): NaN then.
MeanCi optional_mean_ci(const json& j, const char* key) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!j.contains(key) || j.at(key).at("mean").is_null()) return {nan, nan, 0};
  return mean_ci_from(j.at(key));
}

}  // namespace

json to_json(const UpdateRecord& r) {
  return {{"trial", r.trial},
          {"update", r.update},
          {"n", r.n},
          {"expert_steps", r.expert_steps},
          {"expert_episodes", r.expert_episodes},
          {"test_return", ppi::to_json(r.test_return)},
          {"test_discounted", ppi::to_json(r.test_discounted)},
          {"test_per_step", ppi::to_json(r.test_per_step)},
          {"cumulative_reward", r.cumulative_reward},
          {"samples", r.samples},
          {"ess", r.ess},
          {"mh_acceptance", r.mh_acceptance},
          {"world_states", r.world_states},
          {"policy_nodes", r.policy_nodes},
          {"fallbacks", r.fallbacks},
          {"histories", r.histories},
          {"seconds", {r.seconds_inference, r.seconds_planning, r.seconds_test}}};
}

UpdateRecord update_record_from_json(const json& j) {
  UpdateRecord r;
  r.trial = j.at("trial").get<int>();
  r.update = j.at("update").get<int>();
  r.n = j.at("n").get<long long>();
  r.expert_steps = j.at("expert_steps").get<long long>();
  r.expert_episodes = j.at("expert_episodes").get<int>();
  r.test_return = mean_ci_from(j.at("test_return"));
  r.test_discounted = mean_ci_from(j.at("test_discounted"));
  r.test_per_step = optional_mean_ci(j, "test_per_step");
  r.cumulative_reward = j.at("cumulative_reward").get<double>();
  r.samples = j.at("samples").get<int>();
  r.ess = j.at("ess").get<double>();
  r.mh_acceptance = j.at("mh_acceptance").get<double>();
  r.world_states = j.at("world_states").get<double>();
  r.policy_nodes = j.at("policy_nodes").get<double>();
  r.fallbacks = j.at("fallbacks").get<int>();
  r.histories = j.value("histories", -1);
  const json& s = j.at("seconds");
  r.seconds_inference = s.at(0).get<double>();
  r.seconds_planning = s.at(1).get<double>();
  r.seconds_test = s.at(2).get<double>();
  return r;
}

namespace {

json reference_json(const ReferenceRecord& r) {
  return {{"trial", r.trial}, {"cumulative_reward", r.cumulative_reward}, {"test_return", ppi::to_json(r.test_return)},
          {"test_discounted", ppi::to_json(r.test_discounted)}, {"test_per_step", ppi::to_json(r.test_per_step)}};
}

ReferenceRecord reference_from(const json& j) {
  ReferenceRecord r;
  r.trial = j.at("trial").get<int>();
  r.cumulative_reward = j.at("cumulative_reward").get<double>();
  r.test_return = mean_ci_from(j.at("test_return"));
  r.test_discounted = mean_ci_from(j.at("test_discounted"));
  r.test_per_step = optional_mean_ci(j, "test_per_step");
  return r;
}

}  // namespace

json to_json(const MeanCi& m) { return {{"mean", m.mean}, {"ci95", m.ci95}, {"n", m.n}}; }

json to_json(const TrialRecord& r) {
  json updates = json::array();
  for (const UpdateRecord& u : r.updates) updates.push_back(to_json(u));
  json j = {{"trial", r.trial},
            {"updates", updates},
            {"cumulative_reward", r.cumulative_reward},
            {"agent_steps", r.agent_steps},
            {"expert_steps", r.expert_steps},
            {"expert_episodes", r.expert_episodes},
            {"agent_episodes", r.agent_episodes},
            {"random", reference_json(r.random)}};
  if (r.true_model) j["true_model"] = reference_json(*r.true_model);
  if (r.expert) j["expert"] = reference_json(*r.expert);
  return j;
}

TrialRecord trial_record_from_json(const json& j) {
  TrialRecord r;
  r.trial = j.at("trial").get<int>();
  for (const json& u : j.at("updates")) r.updates.push_back(update_record_from_json(u));
  r.cumulative_reward = j.at("cumulative_reward").get<double>();
  r.agent_steps = j.at("agent_steps").get<long long>();
  r.expert_steps = j.at("expert_steps").get<long long>();
  r.expert_episodes = j.at("expert_episodes").get<int>();
  r.agent_episodes = j.at("agent_episodes").get<int>();
  r.random = reference_from(j.at("random"));
  if (j.contains("true_model")) r.true_model = reference_from(j.at("true_model"));
  if (j.contains("expert")) r.expert = reference_from(j.at("expert"));
  return r;
}

std::string rng_state(const Rng& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

Rng rng_from_state(const std::string& state) {
  Rng rng;
  std::istringstream in(state + " ");  // Boost reads a separator after the last word
  in >> rng;
  if (in.fail() || rng_state(rng) != state) throw std::runtime_error("a random stream's saved state is malformed");
  return rng;
}

json TrialCheckpoint::to_json() const {
  std::ostringstream histories;
  data.write_jsonl(histories);
  return {{"format", "ppi-checkpoint"},
          {"version", 1},
          {"trial", trial},
          {"complete", complete},
          {"record", ppi::to_json(record)},
          {"histories", histories.str()},
          {"n", n},
          {"last_update", last_update},
          {"update", update},
          {"fallbacks_before", fallbacks_before},
          {"rng", {{"world", world_rng}, {"expert", expert_rng}, {"act", act_rng}}},
          {"trace_bytes", trace_bytes},
          {"weights_bytes", weights_bytes}};
}

TrialCheckpoint TrialCheckpoint::from_json(const json& j) {
  try {
    if (j.value("format", "") != "ppi-checkpoint") throw std::runtime_error("not a ppi checkpoint");
    TrialCheckpoint c;
    c.trial = j.at("trial").get<int>();
    c.complete = j.at("complete").get<bool>();
    c.record = trial_record_from_json(j.at("record"));
    std::istringstream histories(j.at("histories").get<std::string>());
    c.data = Dataset::read_jsonl(histories, "checkpoint histories");
    c.n = j.at("n").get<long long>();
    c.last_update = j.at("last_update").get<long long>();
    c.update = j.at("update").get<int>();
    c.fallbacks_before = j.at("fallbacks_before").get<int>();
    c.world_rng = j.at("rng").at("world").get<std::string>();
    c.expert_rng = j.at("rng").at("expert").get<std::string>();
    c.act_rng = j.at("rng").at("act").get<std::string>();
    c.trace_bytes = j.at("trace_bytes").get<std::uintmax_t>();
    c.weights_bytes = j.at("weights_bytes").get<std::uintmax_t>();
    return c;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("a checkpoint field is missing or malformed: ") + e.what());
  }
}

}  // namespace ppi
