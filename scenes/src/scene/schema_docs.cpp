// The schema as documentation: `--list-keys` and docs/manual.md's key reference, generated from
// the same table the loader validates with.
#include "animat/scenes/schema.hpp"

#include <algorithm>
#include <map>

#include "schema_table.hpp"

namespace animat::scenes {

using namespace detail;

std::vector<KeyDoc> scene_keys(const Scene& scene) {
  std::vector<KeyDoc> out;
  for (const auto& s : make_specs(scene)) {
    KeyDoc d;
    d.key = s.key;
    d.type = kind_short(s.kind);
    d.unit = s.unit;
    d.value = value_text(s.get(scene));
    d.range = allowed_text(s);
    d.tag = s.tag;
    d.meaning = s.meaning;
    out.push_back(std::move(d));
  }
  return out;
}

std::string format_keys(const std::vector<KeyDoc>& keys) {
  size_t wk = 3, wt = 4, wu = 4, wv = 7, wr = 5, wg = 3;
  for (const auto& k : keys) {
    wk = std::max(wk, k.key.size());
    wt = std::max(wt, k.type.size());
    wu = std::max(wu, k.unit.size());
    wv = std::max(wv, k.value.size());
    wr = std::max(wr, k.range.size());
    wg = std::max(wg, k.tag.size());
  }
  auto pad = [](const std::string& s, size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
  std::string out = pad("key", wk) + "  " + pad("type", wt) + "  " + pad("unit", wu) + "  " + pad("default", wv) +
                    "  " + pad("range", wr) + "  " + pad("tag", wg) + "  meaning\n";
  for (const auto& k : keys)
    out += pad(k.key, wk) + "  " + pad(k.type, wt) + "  " + pad(k.unit, wu) + "  " + pad(k.value, wv) + "  " +
           pad(k.range, wr) + "  " + pad(k.tag, wg) + "  " + k.meaning + "\n";
  return out;
}

std::string format_keys_markdown(const std::vector<KeyDoc>& keys) {
  auto cell = [](std::string v) {
    for (size_t p = v.find('|'); p != std::string::npos; p = v.find('|', p + 2)) v.replace(p, 1, "\\|");
    return v;
  };
  std::string out = "| key | type | unit | default | allowed | source | meaning |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::string> seen;
  // array key ("neural.connections") → its entries' field names and rows of values
  std::vector<std::pair<std::string, std::vector<std::string>>> fields;
  std::map<std::string, std::map<std::string, std::map<std::string, std::string>>> rows;
  for (const auto& k : keys) {
    auto open = k.key.find('[');
    if (open == std::string::npos) {
      out += "| `" + k.key + "` | " + k.type + " | " + k.unit + " | " + cell(k.value) + " | " + cell(k.range) + " | " +
             k.tag + " | " + k.meaning + " |\n";
      continue;
    }
    auto close = k.key.find(']', open);
    std::string array = k.key.substr(0, open), index = k.key.substr(open + 1, close - open - 1);
    std::string field = k.key.substr(close + 2);
    std::string pattern = array + "[i]." + field;
    if (std::find(seen.begin(), seen.end(), pattern) == seen.end()) {
      seen.push_back(pattern);
      out += "| `" + pattern + "` | " + k.type + " | " + k.unit + " | (table below) | " + cell(k.range) + " | " +
             k.tag + " | " + k.meaning + " |\n";
      auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == array; });
      if (it == fields.end()) {
        fields.push_back({array, {}});
        it = fields.end() - 1;
      }
      if (std::find(it->second.begin(), it->second.end(), field) == it->second.end()) it->second.push_back(field);
    }
    rows[array][index][field] = k.value;
  }
  for (const auto& [array, names] : fields) {
    out += "\nDefault `" + array + "` entries:\n\n| i |";
    for (const auto& n : names) out += " " + n + " |";
    out += "\n|---|";
    for (size_t i = 0; i < names.size(); ++i) out += "---|";
    out += "\n";
    std::vector<std::pair<int, const std::map<std::string, std::string>*>> ordered;
    for (const auto& [index, values] : rows[array]) ordered.emplace_back(std::stoi(index), &values);
    std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [index, values] : ordered) {
      out += "| " + std::to_string(index) + " |";
      for (const auto& n : names)
        ((out += ' ') += cell(values->at(n))) += " |";  // appends: GCC 12 -Wrestrict false positive
      out += "\n";
    }
  }
  return out;
}

}  // namespace animat::scenes