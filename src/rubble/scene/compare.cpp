#include "rubble/scene/compare.h"

#include "rubble/scene/reader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

namespace rubble::scene {
namespace {

void flatten(const toml::table& t, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      flatten(*sub, key, out);
      continue;
    }
    std::ostringstream s;
    if (const auto* a = v.as_array())
      s << toml::toml_formatter(*a, toml::format_flags::none);
    else if (v.is_integer())
      s << *v.value_exact<std::int64_t>();
    else if (v.is_floating_point()) {
      // A float keeps a '.' or an exponent, so it never equals an integer.
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", *v.value_exact<double>());
      s << buf;
      if (std::string_view(buf).find_first_of(".eEn") == std::string_view::npos) s << ".0";
    } else if (auto b = v.value_exact<bool>())
      s << (*b ? "true" : "false");
    else if (auto str = v.value_exact<std::string>())
      s << '"' << *str << '"';
    else
      s << toml::toml_formatter(toml::table{{"v", v}}, toml::format_flags::none);
    out[key] = s.str();
  }
}

} // namespace

std::vector<std::pair<std::string, std::string>> flatten_toml(std::string_view text,
                                                              const std::string& source) {
  const toml::table t = parse_toml(std::string(text), source);
  std::map<std::string, std::string> m;
  flatten(t, "", m);
  return {m.begin(), m.end()};
}

std::vector<std::string> differing_keys(std::string_view a, const std::string& source_a,
                                        std::string_view b, const std::string& source_b) {
  const auto fa = flatten_toml(a, source_a), fb = flatten_toml(b, source_b);
  std::vector<std::string> out;
  std::size_t i = 0, j = 0;
  while (i < fa.size() || j < fb.size()) {
    if (j == fb.size() || (i < fa.size() && fa[i].first < fb[j].first)) {
      out.push_back(fa[i++].first);
    } else if (i == fa.size() || fb[j].first < fa[i].first) {
      out.push_back(fb[j++].first);
    } else {
      if (fa[i].second != fb[j].second) out.push_back(fa[i].first);
      ++i;
      ++j;
    }
  }
  return out;
}

std::string scene_hash(std::string_view text, const std::string& source) {
  std::uint64_t h = 14695981039346656037ull;
  auto add = [&](std::string_view s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  for (const auto& [k, v] : flatten_toml(text, source)) {
    add(k);
    add(" = ");
    add(v);
    add("\n");
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool may_change_on_resume(std::string_view key) {
  return key == "time.duration" || key == "indentor.stroke" || key.rfind("output.", 0) == 0;
}

} // namespace rubble::scene
