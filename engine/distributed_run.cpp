#include "engine/distributed_run.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/ranks.hpp"

namespace ppi {

using nlohmann::json;

bool rank_runs_trial(int trial) { return (trial - 1) % Ranks::size() == Ranks::rank(); }

RunGoAhead broadcast_go_ahead(const RunGoAhead& decision) {
  std::string text;
  if (Ranks::rank() == 0) {
    json cps = json::array();
    for (const auto& [t, cp] : decision.checkpoints) cps.push_back(cp.to_json());
    text = json{{"go", decision.go}, {"checkpoints", cps}}.dump();
  }
  const json j = json::parse(Ranks::broadcast(text));
  RunGoAhead out;
  out.go = j.at("go").get<bool>();
  for (const json& c : j.at("checkpoints")) {
    TrialCheckpoint cp = TrialCheckpoint::from_json(c);
    const int t = cp.trial;
    out.checkpoints.emplace(t, std::move(cp));
  }
  return out;
}

ExperimentObserver forwarding_observer(std::function<bool()> interrupted, std::function<bool()> stop_after_update) {
  ExperimentObserver o;
  o.interrupted = std::move(interrupted);
  o.stop_after_update = std::move(stop_after_update);
  // Called under the experiment's lock: one thread at a time sends (MPI_THREAD_SERIALIZED).
  o.on_update = [](const UpdateRecord& row, const UpdateTrace& trace) {
    Ranks::send_to_root(json{{"e", "update"},
                             {"row", to_json(row)},
                             {"trace", RunDirectory::trace_text(trace)},
                             {"weights", RunDirectory::weights_text(trace)}}
                            .dump());
  };
  o.on_trial = [](const TrialRecord& t) { Ranks::send_to_root(json{{"e", "trial"}, {"record", to_json(t)}}.dump()); };
  o.on_checkpoint = [](const TrialCheckpoint& c) { Ranks::send_to_root(json{{"e", "checkpoint"}, {"checkpoint", c.to_json()}}.dump()); };
  o.on_samples = [](int trial, int update, const InferenceResult& res) {
    Ranks::send_to_root(json{{"e", "samples"}, {"files", RunDirectory::sample_files(trial, update, res)}}.dump());
  };
  return o;
}

void send_done(bool interrupted, const std::string& failure) {
  Ranks::send_to_root(json{{"e", "done"}, {"interrupted", interrupted}, {"failure", failure}}.dump());
}

RemoteOutcome receive_remote_events(const RemoteSink& sink) {
  RemoteOutcome out;
  int waiting = Ranks::size() - 1;
  while (waiting > 0) {
    int from = -1;
    const json m = json::parse(Ranks::receive(from));
    const std::string e = m.at("e").get<std::string>();
    try {
      if (e == "update") {
        const UpdateRecord row = update_record_from_json(m.at("row"));
        sink.run->update(row, m.at("trace").get<std::string>(), m.at("weights").get<std::string>());
        if (sink.on_update) sink.on_update(row);
      } else if (e == "trial") {
        const TrialRecord t = trial_record_from_json(m.at("record"));
        sink.run->trial(t);
        if (sink.on_trial) sink.on_trial(t.trial);
      } else if (e == "checkpoint") {
        sink.run->checkpoint(TrialCheckpoint::from_json(m.at("checkpoint")));
      } else if (e == "samples") {
        sink.run->write_files(m.at("files").get<std::vector<std::pair<std::string, std::string>>>());
      } else if (e == "done") {
        --waiting;
        out.interrupted = out.interrupted || m.at("interrupted").get<bool>();
        if (const std::string f = m.at("failure").get<std::string>(); !f.empty()) out.failures.push_back(fmt::format("rank {}: {}", from, f));
      } else {
        throw std::runtime_error(fmt::format("unknown message '{}'", e));
      }
    } catch (const std::exception& ex) {  // keep draining: every other rank must get to say done
      out.failures.push_back(fmt::format("rank 0 writing rank {}'s {}: {}", from, e, ex.what()));
    }
  }
  return out;
}

}  // namespace ppi
