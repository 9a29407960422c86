// Typed options bound to an entry's parameters (engine/option_schema.hpp): one declaration gives
// the signature with the struct's defaults, and the decoder from a checked call.
#include "engine/option_schema.hpp"

#include <catch2/catch.hpp>

#include <map>
#include <string>

#include "engine/registry.hpp"
#include "inference/planning/pbvi.hpp"
#include "inference/planning/planner.hpp"

using namespace ppi;

namespace {

enum class Shape { round, square };
const char* shape_word(Shape s) { return s == Shape::round ? "round" : "square"; }
Shape parse_shape(std::string_view w) { return w == "round" ? Shape::round : Shape::square; }

struct Toy {
  int count = 3;
  long long big = 7;
  double rate = 0.25;
  Shape shape = Shape::square;
  int unbound = 11;  ///< not a parameter: decode keeps the defaults' value
};

OptionSchema<Toy> toy_schema(Toy defaults = {}) {
  OptionSchema<Toy> s{defaults};
  s.integer("count", &Toy::count, "how many").range(1, 10);
  s.integer("big", &Toy::big, "a long count").at_least(0);
  s.real("rate", &Toy::rate, "a rate").range(0, 1);
  s.word("shape", &Toy::shape, {"round", "square"}, shape_word, parse_shape, "its shape");
  return s;
}

ResolvedCall call_of(const std::vector<Param>& params, const std::map<std::string, Value>& given) {
  ResolvedCall c;
  c.entry = "toy";
  for (const Param& p : params) {
    const auto it = given.find(p.name);
    c.args.push_back(Argument{p.name, it != given.end() ? it->second : *p.default_value, it == given.end()});
  }
  return c;
}

}  // namespace

TEST_CASE("option schema: the signature takes its defaults, ranges and docs from the one declaration", "[option_schema]") {
  Toy defaults;
  defaults.count = 5;
  defaults.shape = Shape::round;
  const std::vector<Param> params = toy_schema(defaults).params();
  REQUIRE(params.size() == 4);
  CHECK(params[0].name == "count");
  CHECK(params[0].type == ParamType::integer);
  CHECK(params[0].default_value->integer == 5);
  CHECK(params[0].doc == "how many");
  CHECK(params[0].in_range(10));
  CHECK_FALSE(params[0].in_range(11));
  CHECK(params[1].default_value->integer == 7);
  CHECK(params[2].type == ParamType::real);
  CHECK(params[2].default_value->real == 0.25);
  CHECK(params[3].type == ParamType::word);
  CHECK(params[3].choices == std::vector<std::string>{"round", "square"});
  CHECK(params[3].default_value->text == "round");
}

TEST_CASE("option schema: decode sets every bound member from the call and keeps the rest", "[option_schema]") {
  Toy defaults;
  defaults.unbound = 42;
  const OptionSchema<Toy> s = toy_schema(defaults);
  const Toy all_defaults = s.decode(call_of(s.params(), {}));
  CHECK(all_defaults.count == 3);
  CHECK(all_defaults.big == 7);
  CHECK(all_defaults.rate == 0.25);
  CHECK(all_defaults.shape == Shape::square);
  CHECK(all_defaults.unbound == 42);
  const Toy given = s.decode(call_of(s.params(), {{"count", Value::of_integer(9)},
                                                   {"big", Value::of_integer(1LL << 40)},
                                                   {"rate", Value::of_real(0.5)},
                                                   {"shape", Value::of_word("round")}}));
  CHECK(given.count == 9);
  CHECK(given.big == (1LL << 40));
  CHECK(given.rate == 0.5);
  CHECK(given.shape == Shape::round);
  CHECK(given.unbound == 42);
}

TEST_CASE("option schema: the pbvi entry's defaults are PbviOptions' and its planner gets the call's values", "[option_schema]") {
  const Registry& r = default_registry();
  const PbviOptions defaults;
  const ResolvedCall plain = complete_call(r, EntryKind::planner, "pbvi", {});
  CHECK(plain.integer("beliefs") == defaults.beliefs);
  CHECK(plain.integer("backups") == defaults.backups);
  CHECK(plain.number("prune") == defaults.prune);
  const ResolvedCall set = complete_call(r, EntryKind::planner, "pbvi",
                                         {{"beliefs", Value::of_integer(77)}, {"init", Value::of_word("blind")}, {"prune", Value::of_real(0)}});
  const auto planner = std::dynamic_pointer_cast<const PbviPlanner>(r.require(EntryKind::planner, "pbvi").planner().make(set));
  REQUIRE(planner);
  CHECK(planner->options().beliefs == 77);
  CHECK(planner->options().backups == defaults.backups);
  CHECK(planner->options().init == PbviInit::blind);
  CHECK(planner->options().prune == 0);
}
