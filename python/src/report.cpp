// eostab Python bindings, report area: the paper's reproduction (run_paper),
// its claims table as a list of dicts.
#include <filesystem>
#include <optional>

#include "common.hpp"
#include "eostab/io/data_dir.hpp"
#include "eostab/io/output.hpp"
#include "eostab/paper/paper.hpp"
#include "eostab/analysis/run_json.hpp"

namespace eostab::python {

namespace {

namespace fs = std::filesystem;

struct TempFolder {
  fs::path path;
  TempFolder() {
    std::string tmpl = (fs::temp_directory_path() / "eostab-paper-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw OutputError(tmpl + ": cannot create a temporary folder");
    path = tmpl;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

py::object opt_number(bool has, double v) { return has ? py::object(py::float_(v)) : py::object(py::none()); }

}  // namespace

std::filesystem::path module_data_dir(const char* remedy) {
  // The module's own folder: the build tree's locator, the wheel's data/
  // (pip install), or the cmake --install layout.
  const fs::path module_file(py::module_::import("eostab._eostab").attr("__file__").cast<std::string>());
  fs::path data = data_dir_from(module_file.parent_path(), "data");
  if (data.empty()) data = data_dir_from(module_file.parent_path(), EOSTAB_PY_TO_DATA_DIR);
  if (data.empty())
    throw ScenarioError(module_file.parent_path().string(), 0, 0, "",
                        "no scenarios/ from the module's folder (neither the build tree's locator, data/ nor " +
                            std::string(EOSTAB_PY_TO_DATA_DIR) + "); " + remedy);
  return data;
}

void bind_report(py::module_& m) {
  m.def(
      "paper",
      [](py::handle scenario_dir, py::handle out, py::handle set, int jobs, bool figures) {
        if (jobs < 0)
          throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " +
                                std::to_string(jobs) + ")");
        PaperOptions po;
        if (scenario_dir.is_none()) {
          po.scenario_dir = (module_data_dir("pass scenario_dir") / "scenarios").string();
        } else {
          po.scenario_dir = path_of(scenario_dir, "scenario_dir");
        }
        std::error_code ec;
        if (!fs::is_directory(po.scenario_dir, ec))
          throw ScenarioError(po.scenario_dir, 0, 0, "", "scenario folder not found (scenario_dir)");
        std::optional<TempFolder> tmp;
        if (out.is_none()) {
          tmp.emplace();
          po.out_dir = (tmp->path / "paper").string();
        } else {
          po.out_dir = path_of(out, "out");
        }
        po.overrides = overrides_of(set);
        po.jobs = static_cast<unsigned>(jobs);
        po.figures = figures;
        PaperSummary sum;
        {
          const py::gil_scoped_release nogil;
          io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
          sum = run_paper(po);
        }
        py::list rows;
        for (const ClaimRow& r : sum.rows) {
          py::dict d;
          d["claim"] = r.text;
          d["section"] = r.source;
          d["scenario"] = r.scenario;
          d["unit"] = r.unit;
          d["paper"] = opt_number(r.has_paper, r.paper);
          d["ours"] = opt_number(r.has_ours, r.ours);
          d["difference"] = r.difference;
          d["holds"] = r.held;
          d["reason"] = r.reason;
          d["basis"] = basis_name(r.basis);
          rows.append(d);
        }
        py::list runs;
        for (const ScenarioRun& run : sum.runs) runs.append(to_python(scenario_json(run)));
        py::dict result;
        result["claims"] = rows;
        result["held"] = sum.held;
        result["total"] = sum.claims;
        result["any_diverged"] = sum.any_diverged;
        result["runs"] = runs;
        result["report_markdown"] = sum.report_markdown;
        result["out_dir"] = tmp ? py::object(py::none()) : py::object(py::str(po.out_dir));
        return result;
      },
      py::arg("scenario_dir") = py::none(), py::kw_only(), py::arg("out") = py::none(), py::arg("set") = py::none(),
      py::arg("jobs") = 0, py::arg("figures") = false,
      "The paper's reproduction, as `eostab paper` runs it: the claims table (one dict per row: claim,\n"
      "section, scenario, unit, paper, ours, difference, holds, reason, basis), held/total, the metrics of every\n"
      "run and report.md's text. out: also keep its files there (None: a temporary folder, removed).");
}

}  // namespace eostab::python
