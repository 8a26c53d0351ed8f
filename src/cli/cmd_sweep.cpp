// segmix sweep: the steady segregation index over a range of one case key, e.g. yR_f against
// the normalised overburden P / (rho_B g h) (the manuscript's Fig. 5 axes).
//
// For every value v of KEY: the case with KEY = v, the steady problem
//   0 = d/dy[S(y) gdot c (1 - c) - D dc/dy],  zero flux at the walls,  mean c = c0,
// solved by Newton (as `segmix steady`), and E1 at the mid-height pressure for comparison.
// With a [calibration] in the case, each value is checked against its ranges (as `segmix
// steady` checks one case): --json has "within" per value, and one note on stderr lists the
// values outside. A value whose solve fails stops the sweep: the rows before it are written
// with status "failed: <key> = <value>: <why>" and the exit status is 3. SIGINT/SIGTERM stop
// the sweep after the value being solved: the rows so far are written (status "interrupted by
// signal N") and the exit status is 128 + the signal.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "segmix/cli/common.hpp"
#include "segmix/config/resources.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/schema.hpp"
#include "segmix/numerics/continuum_1d.hpp"

namespace segmix::cli {

namespace {

struct SweepOptions {
  CommonOptions common;
  std::string key;     // SECTION.KEY swept
  std::string values;  // "v1,v2,..."
  std::string range;   // "START:STOP:COUNT"
  bool log = false;    // geometric spacing for --range
  std::optional<std::filesystem::path> csv;
};

std::vector<double> parse_values(const SweepOptions& o) {
  if (o.values.empty() == o.range.empty()) {
    throw config::InputError("--values/--range", o.key, "give exactly one of --values and --range");
  }
  std::vector<double> v;
  if (!o.values.empty()) {
    std::stringstream ss(o.values);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw config::InputError("--values", config::echo(o.values),
                                 fmt::format("\"{}\" is not a number", config::echo(item)));
      }
    }
    return v;
  }
  double start = 0, stop = 0;
  long count = 0;
  char c1 = 0, c2 = 0;
  std::stringstream ss(o.range);
  if (!(ss >> start >> c1 >> stop >> c2 >> count) || c1 != ':' || c2 != ':' || !ss.eof()) {
    throw config::InputError("--range", config::echo(o.range), "expected START:STOP:COUNT");
  }
  if (count < 2) throw config::InputError("--range", o.range, "COUNT must be at least 2");
  // Each value becomes a row of the table (its value, yR_f, E1, P/(rho_B g h): 32 bytes), and
  // with --json 4 JSON numbers more (16 bytes each).
  config::require_memory("--range", o.range, static_cast<double>(count) * (32.0 + 64.0),
                         fmt::format("the table of {} values", count));
  if (o.log && !(start > 0 && stop > 0)) {
    throw config::InputError("--range", o.range, "--log needs START and STOP > 0");
  }
  for (long i = 0; i < count; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(count - 1);
    v.push_back(o.log ? start * std::pow(stop / start, f) : start + f * (stop - start));
  }
  return v;
}

struct Row {
  double value, yR_final, yR_final_analytic, overburden_lithostatic;
  bool within;  // inside the case's calibration envelope (true without a [calibration])
};

// One line on stderr for the values outside the calibration envelope: which values, and the
// ranges they leave (the envelope's own notes, note_calibration_envelope, would be one a value).
// At most kListedValues values are listed (a sweep may have millions), then how many more.
constexpr std::size_t kListedValues = 10;
void note_outside_values(const std::string& key, const config::Case& first, std::size_t count,
                         std::size_t outside, std::span<const std::string> listed,
                         std::span<const config::RangeExcursion> excursions) {
  std::string values, ranges;
  for (const auto& v : listed) values += (values.empty() ? "" : ", ") + v;
  if (outside > listed.size()) values += fmt::format(" and {} more", outside - listed.size());
  for (const auto& e : excursions)
    ranges +=
        fmt::format("{}{} {}-{} {}", ranges.empty() ? "" : ", ", e.quantity,
                    config::format_value(e.range.min), config::format_value(e.range.max), e.unit);
  if (!is_first_rank()) return;
  std::cerr << one_line(
                   fmt::format("segmix sweep: note: {}: {} of {} values of {} ({}) are outside the "
                               "calibration's DEM runs ({}): the closure is extrapolated there",
                               first.source, outside, count, key, values, ranges))
            << '\n';
}

int run_sweep(const SweepOptions& o) {
  if (o.key.find('.') == std::string::npos) {
    throw config::InputError("--key", config::echo(o.key), "expected SECTION.KEY");
  }
  const auto values = parse_values(o);
  auto case_for = [&](double v) {
    auto overrides = o.common.overrides;
    overrides.push_back(fmt::format("{}={}", o.key, config::format_value(v)));
    return load_shared_case(o.common.case_path, overrides);
  };
  // Validate every case before solving any (the steady solve's own checks included), so bad
  // input fails at once and writes nothing. Only the first case is kept (its source and
  // resolved case label the outputs); the others are read again when solved: a long sweep
  // holds one case at a time.
  const config::Case first = case_for(values.front());
  // Each value's place in the calibration envelope (config/calibration_envelope.hpp): the swept
  // key may carry the case out of the ranges its [calibration] records.
  std::vector<bool> within(values.size(), true);
  std::vector<config::RangeExcursion> excursions;  // the ranges left, each once
  std::size_t outside = 0;
  std::vector<std::string> listed;  // the first kListedValues of them, for the note
  for (std::size_t i = 0; i < values.size(); ++i) {
    const config::Case c = i == 0 ? first : case_for(values[i]);
    numerics::check_steady_case(c);
    const auto envelope = config::calibration_envelope(c);
    if (!envelope || envelope->within()) continue;
    within[i] = false;
    if (++outside <= kListedValues) listed.push_back(config::format_value(values[i]));
    for (const auto& e : envelope->outside)
      if (std::none_of(excursions.begin(), excursions.end(),
                       [&](const auto& x) { return x.quantity == e.quantity; }))
        excursions.push_back(e);
  }
  io::OutputGuard guard;
  declare_inputs(guard, o.common.case_path, first);  // the swept key is a number
  if (o.common.h5_output) guard.data_output(*o.common.h5_output, "-o");
  if (o.csv) guard.output(*o.csv, "--csv");
  guard.check_and_lock(is_first_rank());
  if (outside > 0) note_outside_values(o.key, first, values.size(), outside, listed, excursions);
  const io::StopSignals stop;
  std::vector<Row> rows;
  rows.reserve(values.size());
  // A value whose solve fails stops the sweep; the rows before it are results, written with
  // status "failed: ..." (exit status 3).
  std::optional<std::string> failure;
  for (std::size_t i = 0; i < values.size() && !failure && !io::StopSignals::requested(); ++i) {
    const config::Case c = i == 0 ? first : case_for(values[i]);
    try {
      const numerics::SteadyOutcome s = numerics::solve_steady_case(c);
      rows.push_back({values[i], s.yR, numerics::analytic_mean_pressure_yR(c),
                      c.overburden() / c.lithostatic(), within[i]});
    } catch (const config::InputError&) {
      throw;  // checked for every value above
    } catch (const std::runtime_error& e) {
      failure = fmt::format("{} = {}: {}", o.key, config::format_value(values[i]), e.what());
    }
  }
  const int sig = io::StopSignals::requested();
  const std::string status = failure ? "failed: " + *failure
                             : sig   ? io::StopSignals::status()
                                     : std::string("complete");
  if (o.csv) {
    std::string text =
        fmt::format("# {}\n# units: {} as the case key, the others 1 (dimensionless)\n",
                    io::provenance_line(), o.key);
    if (failure)
      text += "# status: " + status + "\n";
    else if (sig)
      text +=
          fmt::format("# status: {} after {} of {} values\n", status, rows.size(), values.size());
    text += o.key + ",yR_final,yR_final_analytic,overburden_lithostatic\n";
    for (const auto& r : rows) {
      text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", r.value, r.yR_final,
                          r.yR_final_analytic, r.overburden_lithostatic);
    }
    io::publish_bytes(*o.csv, {text});
  }
  auto column = [&](double Row::*m) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (const auto& r : rows) v.push_back(r.*m);
    return v;
  };
  if (o.common.h5_output) {
    io::AtomicOutput out(*o.common.h5_output);
    {
      io::H5Writer h5(out.temporary_path());
      io::write_provenance(h5, "sweep", first.resolved_toml);
      io::write_field(h5, "/sweep/values", column(&Row::value));
      io::write_field(h5, "/sweep/yR_final", column(&Row::yR_final));
      io::write_field(h5, "/sweep/yR_final_analytic", column(&Row::yR_final_analytic));
      io::write_field(h5, "/sweep/overburden_lithostatic", column(&Row::overburden_lithostatic));
      h5.attribute("/sweep/values", "key", o.key);
      h5.attribute("/", "status", status);
      io::write_scalars(h5, {});  // no summary numbers: the table is the result
      h5.close();
    }
    out.publish();
  }
  if (o.common.json) {
    nlohmann::json j;
    j["key"] = o.key;
    j["values"] = column(&Row::value);
    j["yR_final"] = column(&Row::yR_final);
    j["yR_final_analytic"] = column(&Row::yR_final_analytic);
    j["overburden_lithostatic"] = column(&Row::overburden_lithostatic);
    if (first.calibration) {
      std::vector<bool> inside;
      inside.reserve(rows.size());
      for (const auto& r : rows) inside.push_back(r.within);
      j["within"] = inside;  // each value's place in the calibration envelope
    }
    j["case"] = nlohmann::json::parse(first.resolved_json);
    j["software"] = io::provenance_json();
    j["status"] = failure ? std::string("failed") : status;
    print_json(j);
  } else {
    fmt::print("segmix sweep: {} over {} values of {}\n", first.source, rows.size(), o.key);
    fmt::print("  {:>14}  {:>10}  {:>10}  {:>14}\n", o.key, "yR_f", "E1(P_bar)", "P/(rho_B g h)");
    for (const auto& r : rows) {
      fmt::print("  {:14.6g}  {:10.6f}  {:10.6f}  {:14.6g}\n", r.value, r.yR_final,
                 r.yR_final_analytic, r.overburden_lithostatic);
    }
  }
  if (failure) {
    throw NumericalFailure(
        fmt::format("{}; the {} value{} before it {} kept{}", *failure, rows.size(),
                    rows.size() == 1 ? "" : "s", rows.size() == 1 ? "is" : "are",
                    o.common.h5_output ? " in " + o.common.h5_output->string() : ""));
  }
  if (sig) {
    std::fprintf(stderr, "segmix sweep: signal %d: stopped after %zu of %zu values%s\n", sig,
                 rows.size(), values.size(),
                 o.common.h5_output || o.csv ? "; their rows are written" : "");
    return io::StopSignals::exit_status(sig);
  }
  return 0;
}

}  // namespace

void register_sweep(CLI::App& app, int& exit_status) {
  auto opts = std::make_shared<SweepOptions>();
  auto* sub = app.add_subcommand(
      "sweep", "Steady yR_f over a range of one case key (e.g. flow.overburden_lithostatic)");
  add_common_options(*sub, opts->common);
  sub->add_option("--key", opts->key, "The case key to sweep, SECTION.KEY")
      ->required()
      ->type_name("SECTION.KEY");
  sub->add_option("--values", opts->values, "Comma-separated values of the key")
      ->type_name("V1,V2,...");
  sub->add_option("--range", opts->range, "COUNT values from START to STOP")
      ->type_name("START:STOP:COUNT");
  sub->add_flag("--log", opts->log, "Space the --range values geometrically");
  sub->add_option("--csv", opts->csv, "Also write the table as CSV")->type_name("FILE.csv");
  sub->footer(std::string(kCalibrationEnvelopeHelp) +
              "; for a sweep, one note lists the values outside, and --json has \"within\", "
              "true or false for each value.");
  sub->callback([opts, &exit_status] { exit_status = guarded([&] { return run_sweep(*opts); }); });
}

}  // namespace segmix::cli
