#include "engine/distributed_run.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/ranks.hpp"

namespace ppi {

using nlohmann::json;

std::vector<RunGoAhead> broadcast_go_ahead(const std::vector<RunGoAhead>& decisions) {
  std::string text;
  if (Ranks::rank() == 0) {
    json all = json::array();
    for (const RunGoAhead& d : decisions) {
      json cps = json::array();
      for (const auto& [t, cp] : d.checkpoints) cps.push_back(cp.to_json());
      all.push_back({{"go", d.go}, {"checkpoints", cps}});
    }
    text = all.dump();
  }
  std::vector<RunGoAhead> out;
  for (const json& j : json::parse(Ranks::broadcast(text))) {
    RunGoAhead d;
    d.go = j.at("go").get<bool>();
    for (const json& c : j.at("checkpoints")) {
      TrialCheckpoint cp = TrialCheckpoint::from_json(c);
      const int t = cp.trial;
      d.checkpoints.emplace(t, std::move(cp));
    }
    out.push_back(std::move(d));
  }
  return out;
}

ExperimentObserver forwarding_observer(int run, std::function<bool()> interrupted, std::function<bool()> stop_after_update) {
  ExperimentObserver o;
  o.interrupted = std::move(interrupted);
  o.stop_after_update = std::move(stop_after_update);
  // Called under the experiment's lock: one thread at a time sends (MPI_THREAD_SERIALIZED).
  o.on_update = [run](const UpdateRecord& row, const UpdateTrace& trace) {
    Ranks::send_to_root(json{{"e", "update"},
                             {"run", run},
                             {"row", to_json(row)},
                             {"trace", RunDirectory::trace_text(trace)},
                             {"weights", RunDirectory::weights_text(trace)}}
                            .dump());
  };
  o.on_trial = [run](const TrialRecord& t) { Ranks::send_to_root(json{{"e", "trial"}, {"run", run}, {"record", to_json(t)}}.dump()); };
  o.on_checkpoint = [run](const TrialCheckpoint& c) {
    Ranks::send_to_root(json{{"e", "checkpoint"}, {"run", run}, {"checkpoint", c.to_json()}}.dump());
  };
  o.on_path = [run](int trial, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses) {
    Ranks::send_to_root(json{{"e", "samples"}, {"run", run}, {"files", RunDirectory::path_files(trial, update, scenery, poses)}}.dump());
  };
  o.on_samples = [run](int trial, int update, const InferenceResult& res) {
    Ranks::send_to_root(json{{"e", "samples"}, {"run", run}, {"files", RunDirectory::sample_files(trial, update, res)}}.dump());
  };
  return o;
}

void send_done(const std::vector<CellOutcome>& runs) {
  json list = json::array();
  for (const CellOutcome& r : runs) list.push_back({{"interrupted", r.interrupted}, {"failure", r.failure}});
  Ranks::send_to_root(json{{"e", "done"}, {"runs", list}}.dump());
}

RemoteOutcome receive_remote_events(const std::vector<RemoteSink>& sinks) {
  RemoteOutcome out;
  out.cells.resize(sinks.size());
  int waiting = Ranks::size() - 1;
  while (waiting > 0) {
    int from = -1;
    const json m = json::parse(Ranks::receive(from));
    const std::string e = m.at("e").get<std::string>();
    try {
      if (e == "done") {
        --waiting;
        const json& runs = m.at("runs");
        for (std::size_t i = 0; i < runs.size() && i < out.cells.size(); ++i) {
          out.cells[i].interrupted = out.cells[i].interrupted || runs[i].at("interrupted").get<bool>();
          if (const std::string f = runs[i].at("failure").get<std::string>(); !f.empty())
            out.cells[i].failures.push_back(fmt::format("rank {}: {}", from, f));
        }
        continue;
      }
      const std::size_t i = m.at("run").get<std::size_t>();
      if (i >= sinks.size() || !sinks[i].run) throw std::runtime_error(fmt::format("a message for run {}, which does not run", i));
      const RemoteSink& sink = sinks[i];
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
      } else {
        throw std::runtime_error(fmt::format("unknown message '{}'", e));
      }
    } catch (const std::exception& ex) {  // keep draining: every other rank must get to say done
      const std::size_t i = m.value("run", std::size_t{0});
      if (i < out.cells.size()) out.cells[i].failures.push_back(fmt::format("rank 0 writing rank {}'s {}: {}", from, e, ex.what()));
    }
  }
  return out;
}

}  // namespace ppi
