#include "report/trials.h"

#include <map>

#include "common/errors.h"
#include "report/csv_table.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

std::vector<Trial> ReadTrials(const fs::path& trials_csv) {
  std::error_code ec;
  if (!fs::exists(trials_csv, ec)) throw InputError(trials_csv.string() + ": missing");
  std::map<std::string, size_t> col;
  std::vector<Trial> out;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c :
         {"label", "group", "td", "precision", "recall", "mean_error_m", "template_radius_m"}) {
      if (!col.count(c))
        throw InputError(
            fmt::format("{}: line 1: no column '{}' in the header", trials_csv.string(), c));
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) {
      const auto it = col.find(name);
      return Field{trials_csv, line, it->first, v[it->second]}.Number();
    };
    Trial t;
    t.label = v[col["label"]];
    t.group = v[col["group"]];
    // The swept value: a number, or a swept flag's true / false as 1 / 0.
    const std::string& x = v[col["td"]];
    t.td = x == "true" ? 1.0 : x == "false" ? 0.0 : num("td");
    t.precision = num("precision");
    t.recall = num("recall");
    t.mean_error_m = num("mean_error_m");
    t.template_radius_m = num("template_radius_m");
    if (col.count("recall_all_frames")) t.recall_all_frames = num("recall_all_frames");
    out.push_back(std::move(t));
  };
  ReadCsv(trials_csv, on_header, on_row);
  if (out.empty()) throw InputError(trials_csv.string() + ": line 2: no trials");
  return out;
}

}  // namespace ratsim::plots
