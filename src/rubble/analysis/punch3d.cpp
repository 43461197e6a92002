#include "rubble/analysis/punch3d.h"

#include "rubble/analysis/plots.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>

namespace rubble::analysis {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// The value of (x, v) at x0 by linear interpolation (x increasing; clamped
// at the ends).
double interpolate(const std::vector<double>& x, const std::vector<double>& v, double x0) {
  if (x.empty()) return nan;
  if (x0 <= x.front()) return v.front();
  if (x0 >= x.back()) return v.back();
  const auto i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), x0) - x.begin());
  const double w = (x0 - x[i - 1]) / (x[i] - x[i - 1]);
  return (1 - w) * v[i - 1] + w * v[i];
}

// The test rows (phase 1) of a record, with y_I increasing (rows where the
// indentor has not moved on from the last are kept; a y_I that goes back is
// dropped, so that interpolation is defined).
struct TestRows {
  std::vector<std::size_t> rows;
  std::vector<double> y;
};

TestRows test_rows(const Table& h) {
  const auto phase = h.column("phase [-]");
  const auto y = h.column("y_I [m]");
  TestRows t;
  for (std::size_t r = 0; r < phase.size(); ++r) {
    if (!(phase[r] > 0.5) || !std::isfinite(y[r])) continue;
    if (!t.y.empty() && y[r] < t.y.back()) continue;
    t.rows.push_back(r);
    t.y.push_back(y[r]);
  }
  if (t.rows.size() < 5)
    throw InputError(cat(h.source, ": only ", t.rows.size(),
                         " test-phase records (phase = 1): too short to analyse"));
  return t;
}

std::vector<double> pick(const Table& h, const std::string& column, const TestRows& t) {
  const auto all = h.column(column);
  std::vector<double> out;
  for (const auto r : t.rows) out.push_back(all[r]);
  return out;
}

// A centred moving average over a window of `width` in y.
std::vector<double> smooth(const std::vector<double>& y, const std::vector<double>& f,
                           double width) {
  std::vector<double> out(f.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    while (hi < f.size() && y[hi] <= y[i] + width / 2) {
      if (std::isfinite(f[hi])) {
        sum += f[hi];
        ++count;
      }
      ++hi;
    }
    while (y[lo] < y[i] - width / 2) {
      if (std::isfinite(f[lo])) {
        sum -= f[lo];
        --count;
      }
      ++lo;
    }
    out[i] = count > 0 ? sum / static_cast<double>(count) : nan;
  }
  return out;
}

Peak peak_of(const std::vector<double>& y, const std::vector<double>& fs) {
  Peak p{-std::numeric_limits<double>::infinity(), 0};
  for (std::size_t i = 0; i < fs.size(); ++i)
    if (fs[i] > p.force) p = {fs[i], y[i]};
  return p;
}

} // namespace

Punch3DAnalysis analyze_punch3d(const Table& h, const Punch3DParameters& p,
                                const Table* reference) {
  const TestRows t = test_rows(h);
  Punch3DAnalysis a;
  a.y = t.y;
  a.f = pick(h, "F_I [N]", t);
  const std::size_t n = a.y.size();
  a.records = static_cast<std::int32_t>(n);
  a.stroke = a.y.back();
  const double width = 0.05 * std::max(a.stroke, 1e-300);

  for (std::size_t i = 0; i < n; ++i)
    if (i == 0 || a.f[i] > a.max_force) {
      a.max_force = a.f[i];
      a.max_y = a.y[i];
    }
  const auto fs = smooth(a.y, a.f, width);
  a.peak = peak_of(a.y, fs);
  // The level after the rise: from the first smoothed value at 90% of the
  // smoothed peak to the end.
  std::size_t from = 0;
  while (from + 1 < n && !(fs[from] >= 0.9 * a.peak.force)) ++from;
  a.level.from_y = a.y[from];
  double sum = 0, sq = 0;
  for (std::size_t i = from; i < n; ++i) sum += a.f[i];
  a.level.mean = sum / static_cast<double>(n - from);
  for (std::size_t i = from; i < n; ++i) sq += (a.f[i] - a.level.mean) * (a.f[i] - a.level.mean);
  a.level.spread = std::sqrt(sq / static_cast<double>(n - from));

  // The rubble load against a reference run.
  Peak load_peak = a.peak;
  if (reference) {
    const TestRows tr = test_rows(*reference);
    const auto fr = pick(*reference, "F_I [N]", tr);
    a.has_reference = true;
    a.reference = reference->source;
    for (std::size_t i = 0; i < n; ++i) {
      a.f_ref.push_back(interpolate(tr.y, fr, a.y[i]));
      a.f_rubble.push_back(a.f[i] - a.f_ref.back());
    }
    a.rubble_peak = peak_of(a.y, smooth(a.y, a.f_rubble, width));
    load_peak = a.rubble_peak;
  }

  // The instrumented wall.
  if (h.find("F_x [N]") >= 0) {
    const auto fx = pick(h, "F_x [N]", t);
    const auto fxs = smooth(a.y, fx, width);
    a.has_wall = true;
    a.wall_initial = fx.front();
    a.wall_at_peak = interpolate(a.y, fxs, load_peak.y);
    const Peak m = peak_of(a.y, fxs);
    a.wall_max = m.force;
    a.wall_max_y = m.y;
    a.wall_end = fxs.back();
    const double f0 = a.wall_initial;
    a.wall_pressed = f0 > 0 && f0 >= wall_pressed_fraction * a.wall_max;
    auto rise = [&a, f0](double v) { return a.wall_pressed ? v / f0 - 1 : nan; };
    a.wall_rise_at_peak = rise(a.wall_at_peak);
    a.wall_rise_max = rise(a.wall_max);
    a.wall_rise_end = rise(a.wall_end);
  }

  // The moving volumes.
  for (const auto& c : h.columns) {
    if (!c.starts_with("V_down_")) continue;
    MovingVolume v;
    v.threshold = std::strtod(c.c_str() + 7, nullptr);
    const auto vol = pick(h, c, t);
    const Peak m = peak_of(a.y, vol);
    v.peak = m.force;
    v.peak_y = m.y;
    v.end = vol.back();
    a.moving.push_back(v);
  }
  if (h.find("V_displaced [m^3]") >= 0)
    a.displaced_volume_end = pick(h, "V_displaced [m^3]", t).back();
  if (h.find("alpha_t [deg]") >= 0) {
    const auto al = pick(h, "alpha_t [deg]", t);
    a.cone_angle_end = al.back();
    double s = 0;
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (a.y[i] >= a.stroke / 2 && std::isfinite(al[i])) {
        s += al[i];
        ++k;
      }
    a.cone_angle_mean = k > 0 ? s / static_cast<double>(k) : nan;
  }
  if (h.find("porosity [-]") >= 0) a.porosity_initial = pick(h, "porosity [-]", t).front();

  // The shear strength: the failure surface A = h x perimeter; the buoyant
  // load as the rate of the rubble's potential energy (gravity and
  // buoyancy) over the level's stretch.
  if (p.rubble_thickness > 0 && p.failure_perimeter > 0) {
    a.shear_area = p.rubble_thickness * p.failure_perimeter;
    a.tau_surface = a.level.mean / a.shear_area;
    if (h.find("E_grav [J]") >= 0 && h.find("E_buoy [J]") >= 0 && a.y.back() > a.y[from]) {
      const auto eg = pick(h, "E_grav [J]", t), eb = pick(h, "E_buoy [J]", t);
      a.buoyant_load = (eg.back() + eb.back() - eg[from] - eb[from]) / (a.y.back() - a.y[from]);
      a.tau_eq21 = (a.level.mean - a.buoyant_load) / a.shear_area;
      a.buoyant_fraction = a.level.mean != 0 ? a.buoyant_load / a.level.mean : nan;
    }
  }
  return a;
}

Punch3DParameters read_punch3d_parameters(const std::filesystem::path& dir) {
  const auto file = (dir / "summary.json").string();
  const io::Json s = io::read_json(dir / "summary.json");
  const auto dim = io::number_member(s, "dimension", file);
  if (!dim || *dim != 3) throw InputError(cat(file, ": not a 3D run"));
  const io::Json* ind = io::member(s, "indentor");
  if (!ind || !ind->is_object())
    throw InputError(cat(file, ": the run has no [indentor]: there is no punch-through to "
                               "analyse"));
  Punch3DParameters p;
  auto num = [&](const char* k) {
    return io::number_member(*ind, k, file, "indentor").value_or(0);
  };
  p.velocity = num("velocity [m/s]");
  p.rubble_thickness = num("rubble_thickness [m]");
  p.failure_perimeter = num("failure_perimeter [m]");
  p.initial_depth = num("initial_depth [m]");
  if (const auto* r = io::member(*ind, "round"); r && r->is_boolean()) p.round = r->get<bool>();
  if (const auto* w = io::string_member(*ind, "wall")) p.wall = *w;
  return p;
}

std::string to_json(const Punch3DAnalysis& a) {
  io::Json moving = io::Json::array();
  for (const auto& v : a.moving)
    moving.push_back(io::Json::object({{"threshold [m/s]", v.threshold},
                                       {"peak [m^3]", v.peak},
                                       {"peak_y [m]", v.peak_y},
                                       {"end [m^3]", v.end}}));
  io::Json j = io::Json::object({
      {"kind", "punch3d"},
      {"run_status", a.run_status},
      {"records", a.records},
      {"stroke [m]", a.stroke},
      {"max_force [N]", a.max_force},
      {"max_y [m]", a.max_y},
      {"peak_force [N]", a.peak.force},
      {"peak_y [m]", a.peak.y},
      {"level_force [N]", a.level.mean},
      {"level_spread [N]", a.level.spread},
      {"level_from_y [m]", a.level.from_y},
  });
  if (a.has_reference) {
    j["reference"] = a.reference;
    j["rubble_peak_force [N]"] = a.rubble_peak.force;
    j["rubble_peak_y [m]"] = a.rubble_peak.y;
  }
  if (a.has_wall) {
    j["wall_initial [N]"] = a.wall_initial;
    j["wall_pressed"] = a.wall_pressed;
    j["wall_at_peak [N]"] = a.wall_at_peak;
    j["wall_max [N]"] = a.wall_max;
    j["wall_max_y [m]"] = a.wall_max_y;
    j["wall_end [N]"] = a.wall_end;
    j["wall_rise_at_peak [-]"] = a.wall_rise_at_peak;
    j["wall_rise_max [-]"] = a.wall_rise_max;
    j["wall_rise_end [-]"] = a.wall_rise_end;
    j["eq_4_1_tan_phi_overstatement [-]"] = a.wall_rise_at_peak;
  }
  j["moving_volumes"] = moving;
  j["displaced_volume_end [m^3]"] = a.displaced_volume_end;
  j["cone_angle_end [deg]"] = a.cone_angle_end;
  j["cone_angle_mean [deg]"] = a.cone_angle_mean;
  j["porosity_initial [-]"] = a.porosity_initial;
  j["shear_area [m^2]"] = a.shear_area;
  j["tau_surface [Pa]"] = a.tau_surface;
  j["buoyant_load [N]"] = a.buoyant_load;
  j["tau_eq_2_1 [Pa]"] = a.tau_eq21;
  j["buoyant_fraction [-]"] = a.buoyant_fraction;
  return io::dump_json(j) + "\n";
}

std::string describe(const Punch3DAnalysis& a) {
  std::ostringstream o;
  o << "3D punch-through: " << a.records << " test records, stroke " << fmt_g(a.stroke, 4) << " m\n"
    << "  F_I peak (smoothed over 5% of the stroke) " << fmt_g(a.peak.force, 4)
    << " N at y_I = " << fmt_g(a.peak.y, 4) << " m; largest record " << fmt_g(a.max_force, 4)
    << " N\n"
    << "  F_I^m (level after the rise, from y_I = " << fmt_g(a.level.from_y, 4) << " m) "
    << fmt_g(a.level.mean, 4) << " +- " << fmt_g(a.level.spread, 3) << " N\n";
  if (a.has_reference)
    o << "  F_R^m (against " << a.reference << ") " << fmt_g(a.rubble_peak.force, 4)
      << " N at y_I = " << fmt_g(a.rubble_peak.y, 4) << " m\n";
  if (a.has_wall && a.wall_pressed)
    o << "  F_x: " << fmt_g(a.wall_initial, 4) << " N at the start, " << fmt_g(a.wall_at_peak, 4)
      << " N at the peak (rise " << fmt_g(100 * a.wall_rise_at_peak, 3) << "%: Eq. 4.1 with "
      << "F_x0 overstates tan(phi) by this), largest " << fmt_g(a.wall_max, 4) << " N (rise "
      << fmt_g(100 * a.wall_rise_max, 3) << "%)\n";
  else if (a.has_wall)
    // A layer that does not press the wall at the start (a covered basin's
    // can rest clear of it): no confinement to rise from.
    o << "  F_x: " << fmt_g(a.wall_initial, 4) << " N at the start (the layer does not press "
      << "the wall, F_x0 below " << fmt_g(100 * wall_pressed_fraction, 2)
      << "% of its largest: the rise and Eq. 4.1's overstatement are undefined), "
      << fmt_g(a.wall_at_peak, 4) << " N at the peak, largest " << fmt_g(a.wall_max, 4) << " N\n";
  for (const auto& v : a.moving)
    o << "  volume moving faster than " << fmt_g(v.threshold, 3) << " m/s: peak "
      << fmt_g(v.peak, 4) << " m^3 at y_I = " << fmt_g(v.peak_y, 4) << " m, " << fmt_g(v.end, 4)
      << " m^3 at the end\n";
  if (std::isfinite(a.cone_angle_end))
    o << "  alpha_t " << fmt_g(a.cone_angle_end, 3) << " deg at the end, "
      << fmt_g(a.cone_angle_mean, 3) << " deg over the second half\n";
  if (a.shear_area > 0)
    o << "  tau over the failure surface (" << fmt_g(a.shear_area, 4) << " m^2) "
      << fmt_g(a.tau_surface, 4) << " Pa; buoyant load " << fmt_g(a.buoyant_load, 4) << " N ("
      << fmt_g(100 * a.buoyant_fraction, 3) << "% of F_I^m); Eq. 2.1 tau " << fmt_g(a.tau_eq21, 4)
      << " Pa\n";
  return o.str();
}

Table mean_records(const std::vector<Table>& histories, const std::vector<std::string>& columns,
                   std::int32_t points) {
  if (histories.empty()) throw InputError("mean records: no run given");
  std::vector<TestRows> rows;
  double stroke = std::numeric_limits<double>::infinity();
  for (const Table& h : histories) {
    rows.push_back(test_rows(h));
    stroke = std::min(stroke, rows.back().y.back());
  }
  Table out;
  out.columns = {"y_I [m]"};
  for (const auto& c : columns) {
    const auto open = c.find(" [");
    const std::string q = c.substr(0, open), unit = open == c.npos ? "" : c.substr(open);
    for (const char* s : {"_mean", "_std", "_min", "_max"}) out.columns.push_back(q + s + unit);
  }
  const std::size_t m = static_cast<std::size_t>(std::max(points, 2));
  out.rows.assign(m, std::vector<double>(out.columns.size()));
  for (std::size_t i = 0; i < m; ++i)
    out.rows[i][0] = stroke * static_cast<double>(i) / static_cast<double>(m - 1);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    std::vector<std::vector<double>> v;
    for (std::size_t k = 0; k < histories.size(); ++k)
      v.push_back(pick(histories[k], columns[c], rows[k]));
    for (std::size_t i = 0; i < m; ++i) {
      double sum = 0, sq = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const double x = interpolate(rows[k].y, v[k], out.rows[i][0]);
        sum += x;
        sq += x * x;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      const double nr = static_cast<double>(v.size()), mean = sum / nr;
      double* r = &out.rows[i][1 + 4 * c];
      r[0] = mean;
      r[1] = std::sqrt(std::max(0.0, sq / nr - mean * mean));
      r[2] = lo;
      r[3] = hi;
    }
  }
  return out;
}

namespace {

void write_table(const std::filesystem::path& file, const Table& t, const std::string& comment) {
  std::ostringstream o;
  o << "# " << comment << "\n";
  for (std::size_t c = 0; c < t.columns.size(); ++c) o << (c ? "," : "") << t.columns[c];
  o << "\n";
  for (const auto& r : t.rows) {
    for (std::size_t c = 0; c < r.size(); ++c) o << (c ? "," : "") << fmt_g(r[c], 10);
    o << "\n";
  }
  io::write_file_atomic(file, o.str());
}

} // namespace

Punch3DAnalysis analyze_run3d(const std::filesystem::path& dir,
                              const std::filesystem::path& reference_dir, bool plots,
                              std::ostream& log) {
  const Table h = read_csv(dir / "history.csv");
  const Punch3DParameters p = read_punch3d_parameters(dir);
  std::string status = "complete";
  if (const io::Json s = io::read_json(dir / "summary.json");
      const auto* st = io::string_member(s, "status"))
    status = *st;
  std::optional<Table> ref;
  if (!reference_dir.empty()) {
    read_punch3d_parameters(reference_dir);
    ref = read_csv(reference_dir / "history.csv");
  }
  Punch3DAnalysis a = analyze_punch3d(h, p, ref ? &*ref : nullptr);
  a.run_status = status;
  if (status != "complete")
    log << "warning: the run is not complete (summary.json: status \"" << status
        << "\"): this analyses the " << h.rows.size() << " records written before it ended\n";
  // The test rows with the rubble load: what mean records and plots read.
  Table rec;
  rec.columns = {"phase [-]", "y_I [m]", "depth_I [m]", "F_I [N]", "F_ref [N]", "F_R [N]"};
  std::vector<std::string> extra;
  for (const auto& c : h.columns)
    if (c == "F_x [N]" || c.starts_with("V_down_") || c == "V_displaced [m^3]" ||
        c == "alpha_t [deg]" || c == "porosity [-]")
      extra.push_back(c);
  rec.columns.insert(rec.columns.end(), extra.begin(), extra.end());
  const TestRows t = test_rows(h);
  std::vector<std::vector<double>> cols;
  for (const auto& c : extra) cols.push_back(pick(h, c, t));
  for (std::size_t i = 0; i < a.y.size(); ++i) {
    std::vector<double> r = {1.0,
                             a.y[i],
                             p.initial_depth + a.y[i],
                             a.f[i],
                             a.has_reference ? a.f_ref[i] : 0.0,
                             a.has_reference ? a.f_rubble[i] : a.f[i]};
    for (const auto& c : cols) r.push_back(c[i]);
    rec.rows.push_back(std::move(r));
  }
  write_table(dir / "records.csv", rec,
              a.has_reference
                  ? cat("test records; F_R = F_I - F_I of ", reference_dir.string())
                  : std::string("test records; no reference run: F_ref = 0, F_R = F_I"));
  io::write_file_atomic(dir / "analysis.json", to_json(a));
  log << describe(a) << "wrote " << (dir / "analysis.json").string() << " and "
      << (dir / "records.csv").string() << "\n";
  if (plots) log << run_plot_script("plot_punch3d.py", {dir.string()});
  return a;
}

void analyze_runs(const std::vector<std::string>& dirs, const std::string& reference,
                  const std::string& mean, bool plots, std::ostream& log) {
  std::vector<Table> records;
  for (const auto& d : dirs) {
    const auto file = (std::filesystem::path(d) / "summary.json").string();
    const io::Json s = io::read_json(std::filesystem::path(d) / "summary.json");
    if (io::number_member(s, "dimension", file).value_or(2) == 3) {
      if (dirs.size() > 1) log << "== " << d << "\n";
      analyze_run3d(d, reference, plots, log);
      records.push_back(read_csv(std::filesystem::path(d) / "records.csv"));
    } else {
      if (!reference.empty() || !mean.empty())
        throw InputError(cat(d, ": a 2D run; --reference and --mean are for 3D runs"));
      analyze_run(d, plots, log);
    }
  }
  if (mean.empty()) return;
  // The columns every run has.
  std::vector<std::string> cols;
  for (const auto& c : records.front().columns) {
    if (c == "phase [-]" || c == "y_I [m]" || c == "depth_I [m]") continue;
    bool all = true;
    for (const auto& r : records) all = all && r.find(c) >= 0;
    if (all) cols.push_back(c);
  }
  const Table m = mean_records(records, cols);
  std::string runs;
  for (const auto& d : dirs) runs += " " + d;
  write_table(mean, m, cat("mean records over ", dirs.size(), " runs:", runs));
  log << "wrote " << mean << " (the mean records of " << dirs.size() << " runs)\n";
  if (plots) log << run_plot_script("plot_punch3d.py", {"--mean", mean});
}

} // namespace rubble::analysis
