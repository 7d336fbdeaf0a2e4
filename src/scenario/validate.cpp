#include "scenario/validate.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "scenario/scenario.hpp"
#include "scenario/schema.hpp"
#include "scenario/units.hpp"

namespace tribo {
namespace {

// A truncated distribution must keep this much of itself: a narrower window is a slip
// (its radii would all sit at one edge), and below it rejection would all but never end.
constexpr double kMinWindowMass = 1e-6;

std::string parent_of(std::string_view path) {
  const auto dot = path.rfind('.');
  return dot == std::string_view::npos ? std::string() : std::string(path.substr(0, dot));
}
std::string leaf_of(std::string_view path) {
  const auto dot = path.rfind('.');
  return std::string(dot == std::string_view::npos ? path : path.substr(dot + 1));
}
std::string join(const std::string &a, std::string_view b) {
  return a.empty() ? std::string(b) : a + "." + std::string(b);
}

// Names allowed directly inside a table with schema path `prefix`: keys and groups.
std::vector<std::string> children_of(const std::string &prefix) {
  std::set<std::string> names;
  for (const auto &k : scenario_schema()) {
    const std::string path(k.path);
    std::string p = parent_of(path);
    std::string child = leaf_of(path);
    // walk up so that groups ("simulation") count as children of ""
    while (!(p == prefix)) {
      if (p.empty()) { child.clear(); break; }
      child = leaf_of(p);
      if (child.ends_with("[]")) child.resize(child.size() - 2);
      p = parent_of(p);
    }
    if (!child.empty()) names.insert(child);
  }
  return {names.begin(), names.end()};
}

bool is_group(const std::string &path) {
  for (const auto &k : scenario_schema())
    if (parent_of(k.path) == path) return true;
  return false;
}

std::string did_you_mean(const std::string &key, const std::vector<std::string> &options) {
  if (key.size() > 64) return {};  // no key is that long: nothing to suggest, and no quadratic work
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const auto &o : options) {
    const std::size_t d = edit_distance(key, o);
    if (d < best_d) { best_d = d; best = o; }
  }
  return best.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", best);
}

std::string show(const toml::node &v) {
  std::ostringstream s;
  if (auto str = v.as_string()) s << '"' << str->get() << '"';
  else if (v.is_table()) s << "a table";
  else if (v.is_array()) s << "an array";
  else s << toml::node_view<const toml::node>(v);
  std::string out = s.str();
  if (out.size() > 60) out = out.substr(0, 57) + "...";
  return out;
}

const char *type_name(const toml::node &v) {
  if (v.is_string()) return "a string";
  if (v.is_integer()) return "an integer";
  if (v.is_floating_point()) return "a number";
  if (v.is_boolean()) return "a boolean";
  if (v.is_table()) return "a table";
  if (v.is_array()) return "an array";
  return "a date or time";
}

class Validator {
 public:
  Validator(std::string file, const std::map<std::string, SourcePlace> &overridden)
      : file_(std::move(file)), overridden_(overridden) {}

  Validated run(const toml::table &doc) {
    Validated out;
    unknown_keys(doc, "", "");  // a misspelt key explains more than the missing key it causes
    table(doc, "", "", out.resolved);
    out.places = std::move(places_);
    return out;
  }

 private:
  SourcePlace place(const toml::node &n, const std::string &display) const {
    if (auto it = overridden_.find(display); it != overridden_.end()) return it->second;
    const auto &src = n.source();
    return {file_, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column)};
  }

  // A key written in the file, or one a --set added (whose own place it has, or one
  // of its parents': an unknown group is met before the key the --set named).
  SourcePlace key_place(const toml::key &key, const std::string &disp) const {
    for (const auto &[path, at] : overridden_)
      if (path == disp || path.starts_with(disp + ".") || path.starts_with(disp + "[")) return at;
    return {file_, static_cast<int>(key.source().begin.line), static_cast<int>(key.source().begin.column)};
  }

  Error unknown_key(const toml::key &key, const std::string &prefix, const std::string &display) const {
    const std::string k(key.str());
    const auto where = prefix.empty() ? std::string("at the top level") : fmt::format("in [{}]", display);
    return Error(fmt::format("unknown key '{}' {}{}", brief(k), where, did_you_mean(k, children_of(prefix))),
                 key_place(key, join(display, k)), brief(join(display, k)));
  }

  [[noreturn]] void fail(const toml::node &n, const std::string &display, const std::string &msg) const {
    throw Error(msg, place(n, display), display);
  }

  void unknown_keys(const toml::table &in, const std::string &prefix, const std::string &display) const {
    for (auto &&[key, value] : in) {
      const std::string k(key.str());
      const std::string path = join(prefix, k);
      const KeySpec *spec = find_key(path);
      if (spec && spec->type == KeyType::TableArray) {
        if (const auto *arr = value.as_array())
          for (std::size_t i = 0; i < arr->size(); ++i)
            if (const auto *t = arr->get(i)->as_table()) unknown_keys(*t, path + "[]", fmt::format("{}[{}]", join(display, k), i));
      } else if (!spec && is_group(path) && value.is_table()) {
        unknown_keys(*value.as_table(), path, join(display, k));
      } else if (!spec) {
        throw unknown_key(key, prefix, display);
      }
    }
  }

  void table(const toml::table &in, const std::string &prefix, const std::string &display,
             toml::table &out) {
    for (auto &&[key, value] : in) {
      const std::string k(key.str());
      const std::string path = join(prefix, k);
      const std::string disp = join(display, k);
      places_[disp] = place(value, disp);
      const KeySpec *spec = find_key(path);
      if (!spec) {
        if (is_group(path) && value.is_table()) {
          auto [it, _] = out.insert(k, toml::table{});
          table(*value.as_table(), path, disp, *it->second.as_table());
          continue;
        }
        throw unknown_key(key, prefix, display);
      }
      if (spec->type == KeyType::TableArray) {
        const auto *arr = value.as_array();
        if (!arr || !arr->is_array_of_tables())
          fail(value, disp, fmt::format("'{}' wants a list of tables ([[{}]] entries), got {}", k, path, type_name(value)));
        toml::array list;
        for (std::size_t i = 0; i < arr->size(); ++i) {
          toml::table entry;
          const std::string d = fmt::format("{}[{}]", disp, i);
          places_[d] = place(*arr->get(i), d);
          table(*arr->get(i)->as_table(), path + "[]", d, entry);
          list.push_back(std::move(entry));
        }
        out.insert(k, std::move(list));
        continue;
      }
      store(out, k, convert_value(*spec, value, k, disp));
    }
    fill_defaults(in, prefix, display, out);
  }

  void fill_defaults(const toml::table &in, const std::string &prefix, const std::string &display,
                     toml::table &out) {
    for (const auto &spec : scenario_schema()) {
      if (parent_of(spec.path) != prefix) continue;
      const std::string k = leaf_of(spec.path);
      if (out.contains(k)) continue;
      if (spec.required) {
        const std::string where = display.empty() ? std::string("the scenario") : fmt::format("[{}]", display);
        throw Error(fmt::format("{} is missing '{}': {}", where, k, spec.help), place(in, display),
                    join(display, k));
      }
      if (spec.fallback.empty()) continue;
      auto parsed = toml::parse(fmt::format("v = {}", spec.fallback));
      store(out, k, convert_value(spec, *parsed.get("v"), k, join(display, k)));
    }
    // groups written nowhere still get their defaults (and required keys are reported)
    for (const auto &child : children_of(prefix)) {
      const std::string path = join(prefix, child);
      if (find_key(path) || out.contains(child) || !is_group(path)) continue;
      auto [it, _] = out.insert(child, toml::table{});
      fill_defaults(in, path, join(display, child), *it->second.as_table());
    }
  }

  double quantity(const KeySpec &spec, const toml::node &v, const std::string &k,
                  const std::string &disp, std::string_view dimension) {
    const auto &want = dimension_named(dimension == "angle" ? "dimensionless" : dimension);
    const auto &named = dimension_named(dimension);
    double value = 0;
    if (auto num = v.value<double>(); num && (v.is_integer() || v.is_floating_point())) {
      value = *num;
    } else if (auto s = v.as_string()) {
      std::string why;
      auto q = parse_quantity(s->get(), &why);
      if (!q)
        fail(v, disp, fmt::format("'{}' wants {} such as \"{}\", got {}: {}", k,
                                  article(named.name), named.example, show(v), why));
      if (!(q->dim == want.dim))
        fail(v, disp, fmt::format("'{}' wants {} such as \"{}\", got {} ({})", k, article(named.name),
                                  named.example, show(v), describe_dimension(q->dim)));
      value = q->value;
    } else {
      fail(v, disp, fmt::format("'{}' wants {} such as \"{}\", got {}", k, article(named.name),
                                named.example, type_name(v)));
    }
    if (!std::isfinite(value) || value < spec.min || value > spec.max)
      fail(v, disp, fmt::format("'{}' must lie in [{:g}, {:g}] (SI), got {:g}", k, spec.min, spec.max, value));
    return value;
  }

  static std::string article(std::string_view name) {
    if (name == "dimensionless") return "a plain number";
    const bool vowel = std::string_view("aeiou").find(name[0]) != std::string_view::npos;
    return fmt::format("{} {}", vowel ? "an" : "a", name);
  }

  std::unique_ptr<toml::node> convert_value(const KeySpec &spec, const toml::node &v, const std::string &k,
                                            const std::string &disp) {
    switch (spec.type) {
      case KeyType::Quantity:
        return std::make_unique<toml::value<double>>(quantity(spec, v, k, disp, spec.dimension));
      case KeyType::Integer: {
        auto i = v.as_integer();
        if (!i) fail(v, disp, fmt::format("'{}' wants an integer, got {}", k, type_name(v)));
        const double d = static_cast<double>(i->get());
        if (d < spec.min || d > spec.max)
          fail(v, disp, fmt::format("'{}' must lie in [{:g}, {:g}], got {}", k, spec.min, spec.max, i->get()));
        return std::make_unique<toml::value<std::int64_t>>(i->get());
      }
      case KeyType::Boolean: {
        auto b = v.as_boolean();
        if (!b) fail(v, disp, fmt::format("'{}' wants true or false, got {}", k, type_name(v)));
        return std::make_unique<toml::value<bool>>(b->get());
      }
      case KeyType::String: {
        auto s = v.as_string();
        if (!s) fail(v, disp, fmt::format("'{}' wants a string, got {}", k, type_name(v)));
        return std::make_unique<toml::value<std::string>>(s->get());
      }
      case KeyType::Choice: {
        auto s = v.as_string();
        if (!s || !in_choices(spec.choices, s->get()))
          fail(v, disp, fmt::format("'{}' wants one of {}, got {}", k, list_choices(spec.choices), show(v)));
        return std::make_unique<toml::value<std::string>>(s->get());
      }
      case KeyType::Strings: {
        auto a = v.as_array();
        if (!a) fail(v, disp, fmt::format("'{}' wants a list of strings, got {}", k, type_name(v)));
        auto out = std::make_unique<toml::array>();
        for (const auto &e : *a) {
          auto s = e.as_string();
          if (!s) fail(e, disp, fmt::format("'{}' wants a list of strings, got an entry that is {}", k, type_name(e)));
          if (!spec.choices.empty() && !in_choices(spec.choices, s->get()))
            fail(e, disp, fmt::format("'{}' entries must be one of {}, got {}", k, list_choices(spec.choices), show(e)));
          out->push_back(s->get());
        }
        return out;
      }
      case KeyType::Vector: {
        auto a = v.as_array();
        if (!a || a->size() != 3)
          fail(v, disp, fmt::format("'{}' wants three values [x, y, z], got {}", k, a ? fmt::format("{} values", a->size()) : type_name(v)));
        auto out = std::make_unique<toml::array>();
        for (const auto &e : *a) out->push_back(quantity(spec, e, k, disp, spec.dimension));
        return out;
      }
      case KeyType::Distribution:
        return distribution(spec, v, k, disp);
      case KeyType::Waveform:
        return waveform(spec, v, k, disp);
      case KeyType::TableArray:
        break;
    }
    fail(v, disp, "internal: unexpected key type");
  }

  std::unique_ptr<toml::node> distribution(const KeySpec &spec, const toml::node &v, const std::string &k,
                                           const std::string &disp) {
    auto out = std::make_unique<toml::table>();
    const auto *t = v.as_table();
    if (!t) {
      const double x = quantity(spec, v, k, disp, spec.dimension);
      out->insert("distribution", "fixed");
      for (const char *f : {"mean", "min", "max"}) out->insert(f, x);
      out->insert("std", 0.0);
      return out;
    }
    static constexpr std::string_view kFields[] = {"distribution", "mean", "std", "min", "max"};
    for (auto &&[key, value] : *t) {
      if (std::find(std::begin(kFields), std::end(kFields), key.str()) == std::end(kFields))
        throw Error(fmt::format("unknown key '{}' in '{}'{}", brief(key.str()), k,
                                did_you_mean(std::string(key.str()), {"distribution", "mean", "std", "min", "max"})),
                    place(value, disp), disp);
    }
    const auto *kind = t->get("distribution");
    const std::string_view kinds = "fixed|uniform|normal|lognormal";
    if (!kind || !kind->is_string() || !in_choices(kinds, kind->as_string()->get()))
      fail(kind ? *kind : v, disp, fmt::format("'{}.distribution' wants one of {}", k, list_choices(kinds)));
    const std::string dist = kind->as_string()->get();
    KeySpec spread = spec;  // a standard deviation may be zero
    spread.min = 0;
    auto get = [&](const char *f) -> std::optional<double> {
      if (const auto *n = t->get(f))
        return quantity(std::string_view(f) == "std" ? spread : spec, *n, fmt::format("{}.{}", k, f), disp, spec.dimension);
      return std::nullopt;
    };
    auto mean = get("mean"), sd = get("std"), lo = get("min"), hi = get("max");
    auto need = [&](const std::optional<double> &x, const char *f) {
      if (!x) fail(v, disp, fmt::format("'{}' with distribution \"{}\" needs '{}'", k, dist, f));
      return *x;
    };
    double m = 0, s = 0, a = 0, b = 0;
    if (dist == "fixed") {
      m = need(mean, "mean"); a = b = m;
    } else if (dist == "uniform") {
      a = need(lo, "min"); b = need(hi, "max"); m = 0.5 * (a + b); s = (b - a) / std::sqrt(12.0);
    } else {
      m = need(mean, "mean"); s = need(sd, "std");
      a = lo.value_or(std::max(spec.min, m - 3 * s));
      b = hi.value_or(m + 3 * s);
      if (dist == "lognormal" && a <= 0) a = spec.min;
    }
    if (!(a <= m && m <= b) || a <= 0)
      fail(v, disp, fmt::format("'{}' needs 0 < min <= mean <= max, got min {:g}, mean {:g}, max {:g}", k, a, m, b));
    if (dist == "normal" || dist == "lognormal") {
      using RK = RadiusDistribution::Kind;
      const RadiusDistribution rd{dist == "normal" ? RK::Normal : RK::LogNormal, m, s, a, b};
      if (const double mass = rd.window_mass(); !(mass >= kMinWindowMass))
        fail(v, disp, fmt::format("'{}' keeps {:.2g} of its {} distribution between min {:.7g} m and max {:.7g} m, under the "
                                  "{:g} it needs: widen [min, max] or lower std",
                                  k, mass, dist, a, b, kMinWindowMass));
    }
    out->insert("distribution", dist);
    out->insert("mean", m);
    out->insert("std", s);
    out->insert("min", a);
    out->insert("max", b);
    return out;
  }

  std::unique_ptr<toml::node> waveform(const KeySpec &spec, const toml::node &v, const std::string &k,
                                       const std::string &disp) {
    auto out = std::make_unique<toml::table>();
    for (const char *f : {"offset", "amplitude", "frequency", "phase", "rate"}) out->insert(f, 0.0);
    const auto *t = v.as_table();
    if (!t) {
      out->insert_or_assign("waveform", "constant");
      out->insert_or_assign("offset", quantity(spec, v, k, disp, spec.dimension));
      return out;
    }
    static const std::vector<std::string> kFields = {"waveform", "offset", "amplitude", "frequency", "phase", "rate"};
    for (auto &&[key, value] : *t)
      if (std::find(kFields.begin(), kFields.end(), std::string(key.str())) == kFields.end())
        throw Error(fmt::format("unknown key '{}' in '{}'{}", brief(key.str()), k, did_you_mean(std::string(key.str()), kFields)),
                    place(value, disp), disp);
    const auto *kind = t->get("waveform");
    const std::string_view kinds = "constant|sine|ramp";
    if (!kind || !kind->is_string() || !in_choices(kinds, kind->as_string()->get()))
      fail(kind ? *kind : v, disp, fmt::format("'{}.waveform' wants one of {}", k, list_choices(kinds)));
    out->insert_or_assign("waveform", kind->as_string()->get());
    const KeySpec frequency{"", KeyType::Quantity, "frequency", "", false, 0, 1e9, "", ""};
    const KeySpec angle{"", KeyType::Quantity, "angle", "", false, -1e3, 1e3, "", ""};
    const KeySpec rate{"", KeyType::Quantity, "dimensionless", "", false, -1e12, 1e12, "", ""};
    for (auto &&[key, value] : *t) {
      const std::string f(key.str());
      if (f == "waveform") continue;
      const std::string name = fmt::format("{}.{}", k, f);
      const double x = f == "frequency" ? quantity(frequency, value, name, disp, "frequency")
                       : f == "phase"   ? quantity(angle, value, name, disp, "angle")
                       : f == "rate"    ? quantity(rate, value, name, disp, "dimensionless")
                                        : quantity(spec, value, name, disp, spec.dimension);
      out->insert_or_assign(f, x);
    }
    return out;
  }

  static void store(toml::table &t, const std::string &k, std::unique_ptr<toml::node> n) {
    n->visit([&](auto &&x) { t.insert_or_assign(k, std::move(x)); });
  }

  static bool in_choices(std::string_view choices, std::string_view s) {
    std::size_t start = 0;
    while (start <= choices.size()) {
      const auto bar = choices.find('|', start);
      const auto word = choices.substr(start, bar == std::string_view::npos ? std::string_view::npos : bar - start);
      if (word == s) return true;
      if (bar == std::string_view::npos) break;
      start = bar + 1;
    }
    return false;
  }
  static std::string list_choices(std::string_view choices) {
    std::string out = "\"";
    for (char c : choices) out += c == '|' ? std::string("\", \"") : std::string(1, c);
    return out + "\"";
  }

  std::string file_;
  const std::map<std::string, SourcePlace> &overridden_;
  std::map<std::string, SourcePlace> places_;
};

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

Validated validate_scenario(const toml::table &doc, const std::string &file,
                            const std::map<std::string, SourcePlace> &overridden) {
  return Validator(file, overridden).run(doc);
}

}  // namespace tribo
