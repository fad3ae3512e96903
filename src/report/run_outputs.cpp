// A run's files: trace CSVs and metrics.json (eostab/report/run_outputs.hpp).
#include "eostab/report/run_outputs.hpp"

#include "eostab/analysis/run_json.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab {

nlohmann::json trace_provenance(const Scenario* sc) { return provenance(kTraceFormat, kTraceFormatVersion, sc); }

void add_trace_csv(io::OutputTransaction& tx, const std::string& name, const Trace& trace, const Scenario* sc) {
  io::OutputFile& file = tx.open_file(name);
  std::string chunk = kTraceCsvHeader;
  chunk += '\n';
  constexpr std::size_t kRows = 4096;
  for (std::size_t i = 0; i < trace.size(); i += kRows) {
    append_trace_csv_rows(trace, i, i + kRows, chunk);
    file.write(chunk);
    chunk.clear();
  }
  if (!chunk.empty()) file.write(chunk);
  file.close();
  tx.write_file(provenance_sidecar_name(name), provenance_sidecar(name, trace_provenance(sc)));
}

std::string trace_file_name(const ControllerRun& run) { return run.result.controller + ".csv"; }

void add_controller_outputs(const Scenario& sc, const ControllerRun& r, io::OutputTransaction& out) {
  add_trace_csv(out, trace_file_name(r), r.result.trace, &sc);
  // [simulation] measured_log: NAME.measured.csv (a name cannot hold a dot, so it never meets another's NAME.csv)
  if (sc.simulation.measured_log) {
    const std::string name = r.result.controller + ".measured.csv";
    out.write_file(name, measured_log_to_csv(r.result.measured));
    out.write_file(provenance_sidecar_name(name), provenance_sidecar(name, provenance(kMeasuredFormat, kMeasuredFormatVersion, &sc)));
  }
}

void add_run_outputs(const ScenarioRun& run, io::OutputTransaction& out) {
  for (const ControllerRun& r : run.runs) add_controller_outputs(run.scenario, r, out);
  out.write_file("metrics.json", scenario_json(run).dump(2) + "\n");
}

void write_run_outputs(const ScenarioRun& run, const std::string& dir) {
  io::OutputTransaction tx(dir);
  add_run_outputs(run, tx);
  tx.commit();
}

}  // namespace eostab
