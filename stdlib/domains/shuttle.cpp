#include "stdlib/domains/shuttle.hpp"

#include <vector>

#include "stdlib/domains/model_builder.hpp"

namespace ppi::domains {
namespace {

enum State { kDockedLrv, kFrontMrv, kSpaceFacingLrv, kBackLrv, kBackMrv, kSpaceFacingMrv, kFrontLrv, kDockedMrv };
enum Action { kTurnAround, kGoForward, kBackup };
enum Obs { kSeeLrv, kSeeMrv, kDockedInMrv, kSeeNothing, kDockedInLrv };

struct Outcome {
  State from;
  State to;
  double p;
};

// Chrisman's dynamics, one line per (state, successor).
const std::vector<Outcome> kTurnAroundTable = {
    {kDockedLrv, kFrontMrv, 1.0},        {kFrontMrv, kBackMrv, 1.0},   {kSpaceFacingLrv, kSpaceFacingMrv, 1.0},
    {kBackLrv, kFrontLrv, 1.0},          {kBackMrv, kFrontMrv, 1.0},   {kSpaceFacingMrv, kSpaceFacingLrv, 1.0},
    {kFrontLrv, kBackLrv, 1.0},          {kDockedMrv, kFrontMrv, 1.0},
};
const std::vector<Outcome> kGoForwardTable = {
    {kDockedLrv, kBackMrv, 1.0},         {kFrontMrv, kFrontMrv, 1.0},  {kSpaceFacingLrv, kFrontMrv, 1.0},
    {kBackLrv, kSpaceFacingLrv, 1.0},    {kBackMrv, kSpaceFacingMrv, 1.0},
    {kSpaceFacingMrv, kFrontLrv, 1.0},   {kFrontLrv, kFrontLrv, 1.0},  {kDockedMrv, kBackMrv, 1.0},
};
const std::vector<Outcome> kBackupTable = {
    {kDockedLrv, kDockedMrv, 1.0},
    {kFrontMrv, kFrontMrv, 0.4},         {kFrontMrv, kSpaceFacingLrv, 0.3},   {kFrontMrv, kBackMrv, 0.3},
    {kSpaceFacingLrv, kSpaceFacingLrv, 0.1}, {kSpaceFacingLrv, kBackLrv, 0.8}, {kSpaceFacingLrv, kFrontLrv, 0.1},
    {kBackLrv, kDockedLrv, 0.7},         {kBackLrv, kBackLrv, 0.3},
    {kBackMrv, kBackMrv, 0.3},           {kBackMrv, kDockedMrv, 0.7},
    {kSpaceFacingMrv, kFrontMrv, 0.1},   {kSpaceFacingMrv, kBackMrv, 0.8},    {kSpaceFacingMrv, kSpaceFacingMrv, 0.1},
    {kFrontLrv, kBackLrv, 0.3},          {kFrontLrv, kSpaceFacingMrv, 0.3},   {kFrontLrv, kFrontLrv, 0.4},
    {kDockedMrv, kDockedMrv, 1.0},
};

struct Sighting {
  State state;
  Obs obs;
  double p;
};
const std::vector<Sighting> kSightings = {
    {kDockedLrv, kDockedInLrv, 1.0},  {kFrontMrv, kSeeMrv, 1.0},
    {kSpaceFacingLrv, kSeeMrv, 0.7},  {kSpaceFacingLrv, kSeeNothing, 0.3},
    {kBackLrv, kSeeNothing, 1.0},     {kBackMrv, kSeeNothing, 1.0},
    {kSpaceFacingMrv, kSeeLrv, 0.7},  {kSpaceFacingMrv, kSeeNothing, 0.3},
    {kFrontLrv, kSeeLrv, 1.0},        {kDockedMrv, kDockedInMrv, 1.0},
};

constexpr double kBumpPenalty = -3.0;
constexpr double kDockReward = 10.0;

}  // namespace

Pomdp shuttle() {
  ModelBuilder m({"docked-lrv", "front-mrv", "space-facing-lrv", "back-lrv", "back-mrv", "space-facing-mrv",
                  "front-lrv", "docked-mrv"},
                 {"turn-around", "go-forward", "backup"},
                 {"see-lrv", "see-mrv", "docked-in-mrv", "see-nothing", "docked-in-lrv"}, 0.95);
  for (const auto& [action, table] : {std::pair{kTurnAround, &kTurnAroundTable},
                                      std::pair{kGoForward, &kGoForwardTable}, std::pair{kBackup, &kBackupTable}})
    for (const Outcome& t : *table) m.transition(action, t.from, t.to, t.p);
  for (const Sighting& o : kSightings) m.observe_all(o.state, o.obs, o.p);
  m.reward(kFrontMrv, kGoForward, kBumpPenalty);
  m.reward(kFrontLrv, kGoForward, kBumpPenalty);
  double dock_probability = 0.0;
  for (const Outcome& t : kBackupTable)
    if (t.from == kBackLrv && t.to == kDockedLrv) dock_probability = t.p;
  m.reward(kBackLrv, kBackup, dock_probability * kDockReward);
  m.start(kDockedMrv, 1.0);
  return m.build();
}

}  // namespace ppi::domains
