#include "rubble/analysis/punch.h"

#include "rubble/analysis/plots.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"
#include "rubble/io/run_dir.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

namespace rubble::analysis {

std::int32_t Table::find(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<std::int32_t>(i);
  return -1;
}

std::vector<double> Table::column(const std::string& name) const {
  const auto i = find(name);
  if (i < 0) throw InputError(cat(source, ": no column '", name, "'"));
  std::vector<double> out(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) out[r] = rows[r][i];
  return out;
}

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Least-squares slope of y over x for the indices in [i0, i1).
double slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t i0,
             std::size_t i1) {
  const double n = static_cast<double>(i1 - i0);
  if (i1 <= i0 + 1) return 0;
  double sx = 0, sy = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double mx = sx / n, my = sy / n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0;
}

} // namespace

Table read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(cat(file.string(), ": no such file (or it cannot be read)"));
  Table t;
  t.source = file.string();
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    auto cells = split_csv(line);
    if (t.columns.empty()) {
      t.columns = std::move(cells);
      continue;
    }
    if (cells.size() != t.columns.size())
      throw InputError(cat(file.string(), ": line ", n, ": ", cells.size(), " values for ",
                           t.columns.size(), " columns"));
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      if (c.empty() || c == "nan" || c == "NaN") {
        row[i] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      char* end = nullptr;
      row[i] = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0')
        throw InputError(cat(file.string(), ": line ", n, ", column '", t.columns[i],
                             "': not a number: '", c, "'"));
    }
    t.rows.push_back(std::move(row));
  }
  if (t.columns.empty()) throw InputError(cat(file.string(), ": empty (no header line)"));
  return t;
}

PunchAnalysis analyze_punch(const Table& h, const PunchParameters& p) {
  // Continuum runs (docs/continuum.md) name the phase "stage [-]" and the
  // indentor displacement "u_I [m]", and have no time: t is then 0.
  const auto phase = h.column(h.find("phase [-]") >= 0 ? "phase [-]" : "stage [-]");
  const auto y_all = h.column(h.find("y_I [m]") >= 0 ? "y_I [m]" : "u_I [m]");
  const auto f_all = h.column("F_I [N/m]");
  const auto t_all =
      h.find("t [s]") >= 0 ? h.column("t [s]") : std::vector<double>(phase.size(), 0.0);
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < phase.size(); ++r)
    if (phase[r] > 0.5 && std::isfinite(f_all[r])) rows.push_back(r);
  if (rows.size() < 5)
    throw InputError(cat(h.source, ": only ", rows.size(),
                         " test-phase records (phase = 1): too short to analyse"));
  std::vector<double> y, f, t;
  for (auto r : rows) {
    y.push_back(y_all[r]);
    f.push_back(f_all[r]);
    t.push_back(t_all[r]);
  }
  const std::size_t n = y.size();
  PunchAnalysis a;
  a.records = static_cast<std::int32_t>(n);
  a.stroke = *std::max_element(y.begin(), y.end());

  // The largest load of the record.
  const std::size_t imax =
      static_cast<std::size_t>(std::max_element(f.begin(), f.end()) - f.begin());
  a.max_force = f[imax];
  a.max_y = y[imax];
  // The peak F_I^m: the failure peak (thesis section 4.3: the peak at the
  // onset of bond failure, followed by a steep drop), i.e. the largest load
  // before the load first falls below half of the largest load so far. Later
  // spikes (blocks wedging between the indentor and the rubble, a 2D effect)
  // can exceed it; they are reported as max_force.
  std::size_t ip = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (f[i] > f[ip]) ip = i;
    if (f[ip] > 0 && f[i] < 0.5 * f[ip]) break;
  }
  a.peak_force = f[ip];
  a.peak_y = y[ip];
  a.peak_t = t[ip];
  {
    std::size_t i1 = 0;
    while (i1 < ip && f[i1] < 0.5 * a.peak_force) ++i1;
    a.initial_stiffness = slope(y, f, 0, std::max<std::size_t>(i1 + 1, 2));
  }
  // The steep drop and the post-peak trend: two straight lines fitted by
  // least squares, one from the peak to a break point and one from there to
  // the end; the break point (searched in the first half of the stroke left
  // after the peak) minimises the total squared error. The drop ends at the
  // break, at the level where the second line starts.
  std::size_t id = ip;
  double post_slope = 0, post_level = f[ip];
  {
    // Prefix sums for O(1) line fits over any range.
    std::vector<double> S(n + 1, 0), X(n + 1, 0), Y(n + 1, 0), XX(n + 1, 0), XY(n + 1, 0),
        YY(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      S[i + 1] = S[i] + 1;
      X[i + 1] = X[i] + y[i];
      Y[i + 1] = Y[i] + f[i];
      XX[i + 1] = XX[i] + y[i] * y[i];
      XY[i + 1] = XY[i] + y[i] * f[i];
      YY[i + 1] = YY[i] + f[i] * f[i];
    }
    struct Fit {
      double sse, slope, intercept;
    };
    auto fit = [&](std::size_t i0, std::size_t i1) { // [i0, i1)
      const double m = S[i1] - S[i0], sx = X[i1] - X[i0], sy = Y[i1] - Y[i0];
      const double sxx = XX[i1] - XX[i0] - sx * sx / m, sxy = XY[i1] - XY[i0] - sx * sy / m,
                   syy = YY[i1] - YY[i0] - sy * sy / m;
      const double b = sxx > 0 ? sxy / sxx : 0;
      return Fit{std::max(0.0, syy - b * sxy), b, (sy - b * sx) / m};
    };
    double best = INFINITY;
    for (std::size_t b = ip + 1; b + 2 < n && y[b] <= y[ip] + 0.5 * (a.stroke - y[ip]); ++b) {
      const Fit f1 = fit(ip, b + 1), f2 = fit(b, n);
      if (f1.sse + f2.sse < best) {
        best = f1.sse + f2.sse;
        id = b;
        post_slope = f2.slope;
        post_level = f2.intercept + f2.slope * y[b];
      }
    }
  }
  a.drop_force = post_level;
  a.drop_y = y[id];
  a.drop = a.peak_force > 0 ? (a.peak_force - a.drop_force) / a.peak_force : 0;
  // Residual: mean over the last fifth of the stroke.
  {
    double s = 0;
    int k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (y[i] >= 0.8 * a.stroke) {
        s += f[i];
        ++k;
      }
    a.residual_force = k > 0 ? s / k : f.back();
  }
  a.post_peak_slope = post_slope;
  // Spikes: excursions above the post-peak line by more than spike_fraction
  // F_I^m after the drop's end.
  {
    bool in = false;
    double top = 0, top_y = 0;
    auto close = [&] {
      ++a.spikes;
      a.spikes_above_peak += top > a.peak_force;
      if (top > a.spike_max_force) {
        a.spike_max_force = top;
        a.spike_max_y = top_y;
      }
    };
    for (std::size_t i = id + 1; i < n; ++i) {
      const double line = post_level + post_slope * (y[i] - y[id]);
      const bool above = f[i] - line > spike_fraction * a.peak_force;
      if (above && (!in || f[i] > top)) {
        top = f[i];
        top_y = y[i];
      }
      if (!above && in) close();
      in = above;
    }
    if (in) close();
  }

  // Displaced areas: the middle threshold.
  std::vector<std::pair<double, std::int32_t>> thresholds;
  for (std::size_t c = 0; c < h.columns.size(); ++c) {
    const std::string& name = h.columns[c];
    // "A_down_<threshold [m/s]> [m^2/m]"
    if (name.rfind("A_down_", 0) == 0)
      thresholds.push_back({std::strtod(name.c_str() + 7, nullptr), static_cast<std::int32_t>(c)});
  }
  std::sort(thresholds.begin(), thresholds.end());
  const double drho_g = (p.water_density - p.rubble_density) * p.gravity;
  std::int32_t area_col = -1;
  if (!thresholds.empty()) {
    const auto& mid = thresholds[thresholds.size() / 2];
    a.threshold = mid.first;
    area_col = mid.second;
  }
  // The plug detached at the peak (thesis Fig. 4.11): the rubble displaced
  // by more than half the indentor's displacement (A_plug), taken once it
  // has clearly moved: at y_plug = max(end of the drop, 5% of the stroke).
  const auto iplug = h.find("A_plug [m^2/m]");
  if (iplug >= 0) {
    a.plug_y = std::max(a.drop_y, 0.05 * a.stroke);
    std::size_t k = ip;
    while (k + 1 < n && y[k] < a.plug_y) ++k;
    a.plug_y = y[k];
    a.plug_area = h.rows[rows[k]][iplug];
  }
  // The plug by its bonds (Publication IV): the rubble still joined to the
  // indentor's section by unbroken bond points at the end of the drop.
  const auto iba = h.find("A_bonded [m^2/m]"), ibl = h.find("F_b_bonded [N/m]"),
             ibt = h.find("bonded_attached [-]");
  if (iba >= 0 && ibl >= 0) {
    const auto& row = h.rows[rows[id]];
    a.bonded_plug_y = y[id];
    a.bonded_plug_area = row[iba];
    a.bonded_plug_load = row[ibl];
    a.bonded_plug_attached = ibt >= 0 && row[ibt] > 0;
  }
  if (ibt >= 0) {
    a.bonded_attached_at_start = h.rows[rows[0]][ibt] > 0.5;
    if (a.bonded_attached_at_start) {
      for (std::size_t i = 1; i < n; ++i)
        if (!(h.rows[rows[i]][ibt] > 0.5)) {
          a.bonded_plug_detach_y = y[i];
          break;
        }
    } else {
      a.warnings.push_back(
          "the rubble under the indentor is not joined to the fixed structure by unbroken bonds "
          "when the test starts (bonded_attached = 0 at the first test record): it hangs from "
          "the indentor section alone, or there is none, so the punch meets no bonded keel and "
          "F_I^m and the Eq. 2.1 estimates say nothing of the bonds' strength (a keel whose "
          "generator counted the indentor section as layer: ridge.anchor = \"fixed\")");
    }
  }
  // First bond failure in the test: beyond the count of the last record
  // before it (points that failed in the bonds' release after settling).
  const auto it = h.find("bonds_failed_tensile [-]"), is = h.find("bonds_failed_shear [-]");
  if (it >= 0 && is >= 0) {
    const double before =
        n > 0 && rows[0] > 0 ? h.rows[rows[0] - 1][it] + h.rows[rows[0] - 1][is] : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& row = h.rows[rows[i]];
      if (row[it] + row[is] > before) {
        a.first_failure_y = y[i];
        if (area_col >= 0) {
          a.plug_area_first_failure = row[area_col];
          a.plug_load_first_failure = drho_g * row[area_col];
        }
        break;
      }
    }
    a.failed_tensile = static_cast<std::int32_t>(h.rows[rows.back()][it]);
    a.failed_shear = static_cast<std::int32_t>(h.rows[rows.back()][is]);
  }

  // Eq. 2.1: tau = (F_I^m - F_b - F_H) / A, A = 2 h (two vertical shear
  // planes through the rubble thickness, per metre).
  a.shear_area = 2 * p.rubble_thickness;
  if (a.shear_area > 0) {
    // The indentor section's own added buoyancy at the peak displacement is
    // part of the measured force in every estimate.
    const double own = p.water_density * p.gravity * p.section_width * a.peak_y;
    auto add = [&](std::string method, double fb) {
      a.estimates.push_back(
          {std::move(method), fb, (a.peak_force - fb - p.hydrodynamic) / a.shear_area});
    };
    if (p.porosity >= 0)
      add("plug under the indentor (alpha = 0)",
          (1 - p.porosity) * drho_g * p.rubble_thickness * p.indentor_width + own);
    if (iplug >= 0)
      add(cat("displaced rubble (the plug at y_I = ", fmt_g(a.plug_y, 3), " m)"),
          drho_g * a.plug_area + own);
    if (a.bonded_plug_y >= 0)
      add(cat("bonded plug (joined to the indentor by unbroken bonds at y_I = ",
              fmt_g(a.bonded_plug_y, 3), " m", a.bonded_plug_attached ? ", still attached" : "",
              ")"),
          a.bonded_plug_load + own);
    // (A continuum run has one of the two: the potential of its body force.)
    const auto ig = h.find("E_grav [J/m]"), ib = h.find("E_buoy [J/m]");
    if (ig >= 0 || ib >= 0) {
      // The rate at which the indentor's work goes into the rubble's (and
      // its own) potential energy while the plug detaches: the least-squares
      // slope of E_grav + E_buoy over y_I from the peak to the end of the
      // drop (at least 3 records).
      std::vector<double> pot(n);
      for (std::size_t i = 0; i < n; ++i)
        pot[i] = (ig >= 0 ? h.rows[rows[i]][ig] : 0.0) + (ib >= 0 ? h.rows[rows[i]][ib] : 0.0);
      const std::size_t i0 = ip, i1 = std::min(n, std::max(id + 1, ip + 3));
      add("recorded rubble motion (d(E_grav + E_buoy)/dy_I from the peak to the drop's end)",
          slope(y, pot, i0, i1));
    }
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& e : a.estimates) {
      lo = std::min(lo, e.tau);
      hi = std::max(hi, e.tau);
    }
    a.tau_spread = a.estimates.size() > 1 && lo > 0 ? hi / lo : 0;
  }
  return a;
}

PunchParameters read_punch_parameters(const std::filesystem::path& dir) {
  const auto file = dir / "summary.json";
  const io::Json s = io::read_json(file);
  const io::Json* ind = io::member(s, "indentor");
  if (!ind)
    throw InputError(cat(file.string(), ": this run has no indentor (a punch-through scene "
                                        "names it in [indentor]); nothing to analyse"));
  // An absent key takes its default; a null one (a non-finite number when
  // the run wrote it) cannot be analysed with.
  auto num = [&](const io::Json* o, const char* parent, const char* key, double fallback) {
    if (!o) return fallback;
    const auto v = io::number_member(*o, key, file.string(), parent);
    if (v && !std::isfinite(*v))
      throw InputError(cat(file.string(), ": key '", parent, ".", key,
                           "' is null (not a finite number): the run's parameters are needed to "
                           "analyse it"));
    return v.value_or(fallback);
  };
  PunchParameters p;
  p.rubble_thickness = num(ind, "indentor", "rubble_thickness [m]", 0);
  p.indentor_width = num(ind, "indentor", "width [m]", 0);
  p.section_width = num(ind, "indentor", "section_width [m]", p.indentor_width);
  p.rubble_density = num(ind, "indentor", "rubble_density [kg/m^3]", 0);
  p.water_density = num(ind, "indentor", "water_density [kg/m^3]", 0);
  p.gravity = num(ind, "indentor", "gravity [m/s^2]", 9.81);
  p.porosity = num(io::member(s, "keel"), "keel", "porosity [-]", -1);
  return p;
}

std::string to_json(const PunchAnalysis& a) {
  io::Json est = io::Json::array();
  for (const auto& e : a.estimates)
    est.push_back(io::Json::object(
        {{"method", e.method}, {"buoyant_load [N/m]", e.buoyant_load}, {"tau [Pa]", e.tau}}));
  io::Json j = io::Json::object({
      {"run_status", a.run_status},
      {"records", a.records},
      {"stroke [m]", a.stroke},
      {"peak_force [N/m]", a.peak_force},
      {"peak_y [m]", a.peak_y},
      {"peak_t [s]", a.peak_t},
      {"initial_stiffness [N/m^2]", a.initial_stiffness},
      {"max_force [N/m]", a.max_force},
      {"max_y [m]", a.max_y},
      {"drop_force [N/m]", a.drop_force},
      {"drop_y [m]", a.drop_y},
      {"drop [-]", a.drop},
      {"residual_force [N/m]", a.residual_force},
      {"post_peak_slope [N/m^2]", a.post_peak_slope},
      {"threshold [m/s]", a.threshold},
      {"plug_y [m]", a.plug_y},
      {"plug_area [m^2/m]", a.plug_area},
      {"first_failure_y [m]", a.first_failure_y},
      {"plug_area_first_failure [m^2/m]", a.plug_area_first_failure},
      {"bonded_plug_y [m]", a.bonded_plug_y},
      {"bonded_plug_area [m^2/m]", a.bonded_plug_area},
      {"bonded_plug_load [N/m]", a.bonded_plug_load},
      {"bonded_plug_attached", a.bonded_plug_attached},
      {"bonded_attached_at_start", a.bonded_attached_at_start},
      {"bonded_plug_detach_y [m]", a.bonded_plug_detach_y},
      {"plug_load_first_failure [N/m]", a.plug_load_first_failure},
      {"spikes [-]", a.spikes},
      {"spikes_above_peak [-]", a.spikes_above_peak},
      {"spike_max_force [N/m]", a.spike_max_force},
      {"spike_max_y [m]", a.spike_max_y},
      {"failed_tensile [-]", a.failed_tensile},
      {"failed_shear [-]", a.failed_shear},
      {"shear_area [m^2/m]", a.shear_area},
      {"tau_spread [-]", a.tau_spread},
      {"eq_2_1", est},
  });
  io::Json w = io::Json::array();
  for (const auto& m : a.warnings) w.push_back(m);
  j["warnings"] = w;
  return io::dump_json(j) + "\n";
}

std::string describe(const PunchAnalysis& a) {
  std::ostringstream o;
  o << "punch-through record: " << a.records << " test records, stroke " << fmt_g(a.stroke)
    << " m\n"
    << "  peak load F_I^m      " << fmt_g(a.peak_force, 5) << " N/m at y_I = " << fmt_g(a.peak_y, 4)
    << " m (t = " << fmt_g(a.peak_t, 5) << " s)\n"
    << "  initial stiffness    " << fmt_g(a.initial_stiffness, 4) << " N/m^2\n"
    << "  largest load         " << fmt_g(a.max_force, 5) << " N/m at y_I = " << fmt_g(a.max_y, 4)
    << " m" << (a.max_y > a.peak_y ? " (after the failure peak)" : "") << "\n"
    << "  drop after the peak  to " << fmt_g(a.drop_force, 5)
    << " N/m at y_I = " << fmt_g(a.drop_y, 4) << " m (" << fmt_g(100 * a.drop, 3)
    << "% of the peak)\n"
    << "  residual load F_I^r  " << fmt_g(a.residual_force, 5)
    << " N/m (last fifth of the stroke)\n"
    << "  post-peak trend      " << fmt_g(a.post_peak_slope, 4) << " N/m^2 ("
    << (a.post_peak_slope < 0 ? "falling" : "not falling") << ")\n"
    << "  spikes after drop    " << a.spikes << " more than " << fmt_g(100 * spike_fraction, 2)
    << "% of the peak above the post-peak line";
  if (a.spikes > 0)
    o << ", the largest " << fmt_g(a.spike_max_force, 5)
      << " N/m at y_I = " << fmt_g(a.spike_max_y, 4) << " m; " << a.spikes_above_peak
      << " above F_I^m";
  o << "\n";
  if (a.plug_y > 0)
    o << "  plug                 " << fmt_g(a.plug_area, 4)
      << " m^2/m of rubble displaced by more than y_I / 2 at y_I = " << fmt_g(a.plug_y, 3)
      << " m\n";
  if (a.bonded_plug_y >= 0)
    o << "  bonded plug          " << fmt_g(a.bonded_plug_area, 4)
      << " m^2/m joined to the indentor by unbroken bonds at y_I = " << fmt_g(a.bonded_plug_y, 3)
      << " m (the drop's end), buoyant load " << fmt_g(a.bonded_plug_load, 4) << " N/m"
      << (a.bonded_plug_attached ? " (still attached to the fixed structure)" : "") << "\n";
  if (a.bonded_plug_detach_y >= 0)
    o << "  bonded plug detaches at y_I = " << fmt_g(a.bonded_plug_detach_y, 4)
      << " m (no longer joined to the fixed structure)\n";
  if (a.first_failure_y >= 0)
    o << "  first bond failure   at y_I = " << fmt_g(a.first_failure_y, 4) << " m; plug "
      << fmt_g(a.plug_area_first_failure, 4) << " m^2/m, buoyant load "
      << fmt_g(a.plug_load_first_failure, 4) << " N/m\n";
  o << "  failed bond points   " << a.failed_tensile << " tensile, " << a.failed_shear
    << " shear\n";
  if (!a.estimates.empty()) {
    o << "  shear strength, Eq. 2.1 (A = 2h = " << fmt_g(a.shear_area, 4) << " m^2/m, F_H = 0):\n";
    for (const auto& e : a.estimates)
      o << "    " << e.method << ": F_b = " << fmt_g(e.buoyant_load, 4)
        << " N/m, tau = " << fmt_g(e.tau / 1e3, 4) << " kPa\n";
    if (a.tau_spread > 0) o << "    largest / smallest tau: " << fmt_g(a.tau_spread, 3) << "\n";
  }
  for (const auto& m : a.warnings) o << "warning: " << m << "\n";
  return o.str();
}

PunchAnalysis analyze_run(const std::filesystem::path& dir, bool plots, std::ostream& log) {
  const Table h = read_csv(dir / "history.csv");
  // Rows out of time order are the sign of two runs written into one
  // history: nothing in it can be trusted.
  if (const auto ti = h.find("t [s]"); ti >= 0)
    for (std::size_t r = 1; r < h.rows.size(); ++r)
      if (h.rows[r][ti] < h.rows[r - 1][ti])
        throw InputError(cat(h.source, ": the time goes backwards at record ", r + 1,
                             " (t = ", h.rows[r][ti], " s after ", h.rows[r - 1][ti],
                             " s): the history mixes two runs; rerun the scene"));
  const PunchParameters p = read_punch_parameters(dir);
  // An incomplete run is analysed as far as it was recorded, and says so.
  std::string status = "complete";
  if (const io::Json s = io::read_json(dir / "summary.json");
      const auto* st = io::string_member(s, "status"))
    status = *st;
  PunchAnalysis a = analyze_punch(h, p);
  a.run_status = status;
  if (status != "complete")
    log << "warning: the run is not complete (summary.json: status \"" << status << "\""
        << (status != "running"             ? ""
            : io::run_directory_in_use(dir) ? ": it is running now"
                                            : ", but no run holds its directory: it was killed")
        << "): this analyses the " << h.rows.size() << " records written before it ended\n";
  io::write_file_atomic(dir / "analysis.json", to_json(a));
  log << describe(a) << "wrote " << (dir / "analysis.json").string() << "\n";
  if (plots) log << run_plot_script("plot_punch.py", {dir.string()});
  return a;
}

} // namespace rubble::analysis
