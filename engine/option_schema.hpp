#pragma once
// A typed options struct's parameters, declared once: each setting binds a Param (name, doc,
// range, choices) to a member of the struct, so the same declaration gives the entry's signature,
// its defaults (the members' values in the defaults the schema is made with), the decoder from a
// checked call, the reference docs and the command-line flags built from the signature
// (`ppi solve --beliefs 100`).
// A member is a pointer to a member of the struct or a function returning a reference to one
// nested deeper (`[](IpomdpOptions& o) -> int& { return o.sampler.max_states; }`).
//
//   OptionSchema<PbviOptions> s{PbviOptions{}};
//   s.integer("beliefs", &PbviOptions::beliefs, "size of the belief set").range(1, 10000000);
//   s.word("init", &PbviOptions::init, pbvi_init_names(), to_string, parse_pbvi_init, "Γ_0: ...");
//   entry.params = s.params();                        // defaults: PbviOptions{}'s values
//   const PbviOptions o = s.decode(call);             // every bound member from the call
#include <deque>
#include <functional>
#include <type_traits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/registry.hpp"

namespace ppi {

/// The parameters of `Options`, each bound to one of its members.
template <class Options>
class OptionSchema {
 public:
  /// `defaults`: the struct whose members give the parameters' defaults, and decode's starting point.
  explicit OptionSchema(Options defaults) : defaults_(std::move(defaults)) {}

  /// A whole-number setting stored in `member` (any integer type): a pointer to a member of
  /// Options, or a function of Options& returning a reference to a nested one.
  template <class Access>
  Param& integer(std::string name, Access member, std::string doc) {
    using Int = std::remove_reference_t<std::invoke_result_t<Access, Options&>>;
    static_assert(std::is_integral_v<Int>);
    Field& f = add(Param::integer(std::move(name), std::move(doc)).defaults_to(static_cast<double>(default_of(member))));
    f.decode = [member, n = f.param.name](const ResolvedCall& c, Options& o) { std::invoke(member, o) = static_cast<Int>(c.integer(n)); };
    return f.param;
  }

  /// A real-valued setting stored in `member` (as for integer).
  template <class Access>
  Param& real(std::string name, Access member, std::string doc) {
    Field& f = add(Param::real(std::move(name), std::move(doc)).defaults_to(default_of(member)));
    f.decode = [member, n = f.param.name](const ResolvedCall& c, Options& o) { std::invoke(member, o) = c.number(n); };
    return f.param;
  }

  /// A setting written as one of `choices`, stored in `member` through `parse` (its word for the
  /// default through `to_text`).
  template <class Access, class ToText, class Parse>
  Param& word(std::string name, Access member, std::vector<std::string> choices, ToText to_text, Parse parse, std::string doc) {
    Field& f = add(Param::word(std::move(name), std::move(choices), std::move(doc)).defaults_to(Value::of_word(std::string(to_text(default_of(member))))));
    f.decode = [member, parse, n = f.param.name](const ResolvedCall& c, Options& o) { std::invoke(member, o) = parse(c.word(n)); };
    return f.param;
  }

  /// A parameter whose value is not a plain member (a concentration that may carry a hyperprior,
  /// a Dirichlet row): `param` as declared, with its own default, and the code that stores it.
  Param& custom(Param param, std::function<void(const ResolvedCall&, Options&)> decode) {
    Field& f = add(std::move(param));
    f.decode = std::move(decode);
    return f.param;
  }

  /// The entry's signature, in declaration order.
  std::vector<Param> params() const {
    std::vector<Param> out;
    for (const Field& f : fields_) out.push_back(f.param);
    return out;
  }

  /// The defaults with every bound member set from the checked call `c` (which has them all).
  Options decode(const ResolvedCall& c) const {
    Options o = defaults_;
    for (const Field& f : fields_) f.decode(c, o);
    return o;
  }

  const Options& defaults() const { return defaults_; }

 private:
  struct Field {
    Param param;
    std::function<void(const ResolvedCall&, Options&)> decode;
  };
  Field& add(Param p) { return fields_.emplace_back(Field{std::move(p), {}}); }
  template <class Access>
  auto default_of(Access member) const {
    Options d = defaults_;  // a copy: an accessor takes Options&
    return std::invoke(member, d);
  }

  Options defaults_;
  std::deque<Field> fields_;  // a deque: the Param& a declaration returns stays valid as more are added
};

}  // namespace ppi
