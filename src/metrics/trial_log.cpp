#include "imacatch/error.hpp"
#include "imacatch/metrics/trial_log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <iterator>
#include <ostream>
#include <string_view>
#include <unordered_map>

namespace imacatch::metrics {

const char* to_string(Phase p) { return p == Phase::POC ? "POC" : "PRC"; }

void Label::set(std::string_view s) noexcept {
  const std::size_t n = std::min(s.size(), text.size() - 1);
  for (std::size_t i = 0; i < n; ++i) text[i] = s[i];
  text[n] = '\0';
}

std::string_view Label::view() const noexcept { return std::string_view(text.data()); }

namespace {
void put(std::ostream& out, double v) {
  if (std::isnan(v)) return;  // empty field = not available
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  out << buf;
}
void put3(std::ostream& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    out << ',';
    put(out, v[i]);
  }
}
}  // namespace

std::string csv_text_field(const std::string& s) {
  std::string o = s;
  for (char& c : o) {
    if (c == ',') c = ';';
    else if (c == '"') c = '\'';
    else if (c == '\n' || c == '\r') c = ' ';
  }
  return o;
}

void write_csv(const TrialLog& log, std::ostream& out) {
  out << "t_s,phase,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,xd_m,yd_m,zd_m,ball_x_m,ball_y_m,ball_z_m,"
         "ball_vx_mps,ball_vy_mps,ball_vz_mps,Fx_N,Fy_N,Fz_N,in_contact,Kp_z";
  for (int j = 1; j <= 7; ++j) out << ",tau" << j << "_Nm";
  out << ",w_fd";
  for (int j = 1; j <= 7; ++j) out << ",tau_cmd" << j << "_Nm";
  out << ",safety_locked";
  for (int j = 1; j <= 7; ++j) out << ",q" << j << "_rad";
  out << ",ball_est_x_m,ball_est_y_m,ball_est_z_m,xc_est_x_m,xc_est_y_m,xc_est_z_m,tc_est_s,Kd_z,measurement,"
         "Fx_raw_N,Fy_raw_N,Fz_raw_N,ball_mass_kg,released,lock_reason,m_u_kg,plan_status,controller_status,box_limited,"
         "torque_saturated,normal_x,normal_y,normal_z\n";
  const std::string reason = csv_text_field(log.lock_reason);
  for (const auto& r : log.rows) {
    put(out, r.t_s);
    out << ',' << to_string(r.phase);
    put3(out, r.x_m);
    put3(out, r.v_mps);
    put3(out, r.xd_m);
    put3(out, r.ball_x_m);
    put3(out, r.ball_v_mps);
    put3(out, r.F_N);
    out << ',' << (r.in_contact ? 1 : 0) << ',';
    put(out, r.Kp_z);
    for (double t : r.tau_Nm) {
      out << ',';
      put(out, t);
    }
    out << ',';
    put(out, r.w_fd);
    for (double t : r.tau_cmd_Nm) {
      out << ',';
      put(out, t);
    }
    out << ',' << (r.safety_locked ? 1 : 0);
    for (double q : r.q_rad) {
      out << ',';
      put(out, q);
    }
    put3(out, r.ball_est_m);
    put3(out, r.xc_est_m);
    out << ',';
    put(out, r.tc_est_s);
    out << ',';
    put(out, r.Kd_z);
    out << ',' << (r.measurement ? 1 : 0);
    put3(out, r.F_raw_N);
    out << ',';
    put(out, log.ball_mass_kg);
    out << ',' << (r.t_s >= log.t_release_s - 1e-12 ? 1 : 0) << ',';
    if (r.safety_locked) out << reason;
    out << ',';
    put(out, r.m_u_kg);
    out << ',' << csv_text_field(std::string(r.plan_status.view())) << ',' << csv_text_field(std::string(r.controller_status.view()));
    out << ',' << (r.box_limited ? 1 : 0) << ',' << (r.torque_saturated ? 1 : 0);
    put3(out, r.normal);
    out << '\n';
  }
}

// ---------------------------------------------------------------------------------------------
// Reader.
namespace {

enum class Kind : std::uint8_t { Num, Flag, Phase, Time, Mass, Released, Reason, Text };
using Setter = void (*)(LogRow&, double);
using TextSetter = void (*)(LogRow&, std::string_view);

struct ColDef {
  std::string name;
  bool required;
  Kind kind;
  Setter set;  // Num and Flag columns
  TextSetter text = nullptr;  // Text columns
};

template <int I> void set_x(LogRow& r, double v) { r.x_m[I] = v; }
template <int I> void set_v(LogRow& r, double v) { r.v_mps[I] = v; }
template <int I> void set_xd(LogRow& r, double v) { r.xd_m[I] = v; }
template <int I> void set_bx(LogRow& r, double v) { r.ball_x_m[I] = v; }
template <int I> void set_bv(LogRow& r, double v) { r.ball_v_mps[I] = v; }
template <int I> void set_f(LogRow& r, double v) { r.F_N[I] = v; }
template <int I> void set_fraw(LogRow& r, double v) { r.F_raw_N[I] = v; }
template <int I> void set_normal(LogRow& r, double v) { r.normal[I] = v; }
template <int I> void set_tau(LogRow& r, double v) { r.tau_Nm[I] = v; }
template <int I> void set_tauc(LogRow& r, double v) { r.tau_cmd_Nm[I] = v; }
template <int I> void set_q(LogRow& r, double v) { r.q_rad[I] = v; }
template <int I> void set_be(LogRow& r, double v) { r.ball_est_m[I] = v; }
template <int I> void set_xc(LogRow& r, double v) { r.xc_est_m[I] = v; }

template <void (*S0)(LogRow&, double), void (*S1)(LogRow&, double), void (*S2)(LogRow&, double)>
void add3v(std::vector<ColDef>& d, const char* a, const char* b, const char* c, bool req) {
  d.push_back({a, req, Kind::Num, S0});
  d.push_back({b, req, Kind::Num, S1});
  d.push_back({c, req, Kind::Num, S2});
}

template <void (*S0)(LogRow&, double), void (*S1)(LogRow&, double), void (*S2)(LogRow&, double),
          void (*S3)(LogRow&, double), void (*S4)(LogRow&, double), void (*S5)(LogRow&, double),
          void (*S6)(LogRow&, double)>
void add7(std::vector<ColDef>& d, const std::string& prefix, const std::string& suffix, bool req) {
  const Setter s[7] = {S0, S1, S2, S3, S4, S5, S6};
  for (int j = 0; j < 7; ++j) d.push_back({prefix + std::to_string(j + 1) + suffix, req, Kind::Num, s[j]});
}

const std::vector<ColDef>& columns() {
  static const std::vector<ColDef> defs = [] {
    std::vector<ColDef> d;
    d.push_back({"t_s", true, Kind::Time, nullptr});
    d.push_back({"phase", true, Kind::Phase, nullptr});
    add3v<set_x<0>, set_x<1>, set_x<2>>(d, "x_m", "y_m", "z_m", true);
    add3v<set_v<0>, set_v<1>, set_v<2>>(d, "vx_mps", "vy_mps", "vz_mps", true);
    add3v<set_xd<0>, set_xd<1>, set_xd<2>>(d, "xd_m", "yd_m", "zd_m", true);
    add3v<set_bx<0>, set_bx<1>, set_bx<2>>(d, "ball_x_m", "ball_y_m", "ball_z_m", true);
    add3v<set_bv<0>, set_bv<1>, set_bv<2>>(d, "ball_vx_mps", "ball_vy_mps", "ball_vz_mps", true);
    add3v<set_f<0>, set_f<1>, set_f<2>>(d, "Fx_N", "Fy_N", "Fz_N", true);
    d.push_back({"in_contact", true, Kind::Flag, [](LogRow& r, double v) { r.in_contact = v != 0.0; }});
    d.push_back({"Kp_z", true, Kind::Num, [](LogRow& r, double v) { r.Kp_z = v; }});
    add7<set_tau<0>, set_tau<1>, set_tau<2>, set_tau<3>, set_tau<4>, set_tau<5>, set_tau<6>>(d, "tau", "_Nm", true);
    d.push_back({"w_fd", true, Kind::Num, [](LogRow& r, double v) { r.w_fd = v; }});
    add7<set_tauc<0>, set_tauc<1>, set_tauc<2>, set_tauc<3>, set_tauc<4>, set_tauc<5>, set_tauc<6>>(d, "tau_cmd", "_Nm",
                                                                                                     false);
    d.push_back({"safety_locked", false, Kind::Flag, [](LogRow& r, double v) { r.safety_locked = v != 0.0; }});
    add7<set_q<0>, set_q<1>, set_q<2>, set_q<3>, set_q<4>, set_q<5>, set_q<6>>(d, "q", "_rad", false);
    add3v<set_be<0>, set_be<1>, set_be<2>>(d, "ball_est_x_m", "ball_est_y_m", "ball_est_z_m", false);
    add3v<set_xc<0>, set_xc<1>, set_xc<2>>(d, "xc_est_x_m", "xc_est_y_m", "xc_est_z_m", false);
    d.push_back({"tc_est_s", false, Kind::Num, [](LogRow& r, double v) { r.tc_est_s = v; }});
    d.push_back({"Kd_z", false, Kind::Num, [](LogRow& r, double v) { r.Kd_z = v; }});
    d.push_back({"measurement", false, Kind::Flag, [](LogRow& r, double v) { r.measurement = v != 0.0; }});
    add3v<set_fraw<0>, set_fraw<1>, set_fraw<2>>(d, "Fx_raw_N", "Fy_raw_N", "Fz_raw_N", false);
    d.push_back({"ball_mass_kg", false, Kind::Mass, nullptr});
    d.push_back({"released", false, Kind::Released, nullptr});
    d.push_back({"lock_reason", false, Kind::Reason, nullptr});
    d.push_back({"m_u_kg", false, Kind::Num, [](LogRow& r, double v) { r.m_u_kg = v; }});
    d.push_back({"plan_status", false, Kind::Text, nullptr, [](LogRow& r, std::string_view f) { r.plan_status.set(f); }});
    d.push_back({"controller_status", false, Kind::Text, nullptr,
                 [](LogRow& r, std::string_view f) { r.controller_status.set(f); }});
    d.push_back({"box_limited", false, Kind::Flag, [](LogRow& r, double v) { r.box_limited = v != 0.0; }});
    d.push_back({"torque_saturated", false, Kind::Flag, [](LogRow& r, double v) { r.torque_saturated = v != 0.0; }});
    add3v<set_normal<0>, set_normal<1>, set_normal<2>>(d, "normal_x", "normal_y", "normal_z", false);
    return d;
  }();
  return defs;
}

std::string_view trim(std::string_view f) {
  while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
  while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
  return f;
}

// Parses a whole field as a number; false when malformed. An empty field is NaN.
bool parse_number(std::string_view f, double& v) {
  f = trim(f);
  if (f.empty()) {
    v = kNotAvailable;
    return true;
  }
  if (f.front() == '+') f.remove_prefix(1);
  const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
  return res.ec == std::errc() && res.ptr == f.data() + f.size();
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

}  // namespace

namespace {

constexpr std::size_t kIgnored = static_cast<std::size_t>(-1);

// The file's lines, one at a time, with the line number for error messages.
class LineReader {
public:
  explicit LineReader(std::string_view text) : rest_(text) {}
  bool next(std::string_view& line) {
    if (rest_.empty()) return false;
    const std::size_t nl = rest_.find('\n');
    line = rest_.substr(0, nl);
    rest_ = nl == std::string_view::npos ? std::string_view() : rest_.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no_;
    return true;
  }
  bool only_blank_left() const { return rest_.find_first_not_of(" \t\r\n") == std::string_view::npos; }
  std::size_t line_no() const { return line_no_; }

private:
  std::string_view rest_;
  std::size_t line_no_ = 0;
};

// Header column -> column definition (kIgnored: unknown or repeated), and which definitions exist.
struct CsvHeader {
  std::vector<std::size_t> col_def;
  std::vector<bool> present;
};

CsvHeader parse_header(std::string_view line, const std::string& source) {
  std::vector<std::string_view> fields;
  split(line, fields);
  const auto& defs = columns();
  std::unordered_map<std::string, std::size_t> def_of;
  for (std::size_t d = 0; d < defs.size(); ++d) def_of.emplace(defs[d].name, d);
  CsvHeader h{std::vector<std::size_t>(fields.size(), kIgnored), std::vector<bool>(defs.size(), false)};
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const auto it = def_of.find(std::string(trim(fields[c])));
    if (it == def_of.end() || h.present[it->second]) continue;  // unknown or repeated: ignored
    h.col_def[c] = it->second;
    h.present[it->second] = true;
  }
  for (std::size_t d = 0; d < defs.size(); ++d) {
    if (defs[d].required && !h.present[d]) throw FileError(source, "missing required column '" + defs[d].name + "'");
  }
  return h;
}

// Prototype row: optional numeric columns the file lacks are NaN, missing flags 0.
LogRow prototype_row(const CsvHeader& h) {
  const auto& defs = columns();
  LogRow proto;
  proto.ball_est_m.setConstant(kNotAvailable);
  proto.xc_est_m.setConstant(kNotAvailable);
  for (std::size_t d = 0; d < defs.size(); ++d) {
    if (h.present[d] || !defs[d].set) continue;
    defs[d].set(proto, defs[d].kind == Kind::Num ? kNotAvailable : 0.0);
  }
  return proto;
}

// What a data row says about the whole log besides its own values.
struct RowFacts {
  bool released = false;
};

struct LogFacts {
  bool have_mass = false, have_release = false;
};

// One field of a data row into r (and the log-wide facts it carries).
void parse_field(const ColDef& def, std::string_view field, const std::string& source, std::size_t line_no, LogRow& r,
                 RowFacts& row, LogFacts& facts, TrialLog& log) {
  auto bad = [&](const std::string& what) {
    return FileError(ErrorSite::at_line(source, line_no, "column '" + def.name + "'"), what + " '" + std::string(field) + "'");
  };
  const std::string_view f = trim(field);
  switch (def.kind) {
    case Kind::Phase:
      if (f == "PRC") r.phase = Phase::PRC;
      else if (f == "POC") r.phase = Phase::POC;
      else throw bad("expected PRC or POC, got");
      return;
    case Kind::Text:
      def.text(r, f);
      return;
    case Kind::Reason:
      if (!f.empty() && log.lock_reason.empty()) log.lock_reason = std::string(f);
      return;
    default:
      break;
  }
  double v = 0.0;
  if (!parse_number(field, v)) throw bad("malformed number");
  switch (def.kind) {
    case Kind::Time:
      if (!std::isfinite(v)) throw bad("time must be a finite number, got");
      r.t_s = v;
      break;
    case Kind::Num:
      def.set(r, v);
      break;
    case Kind::Flag:
      def.set(r, std::isnan(v) ? 0.0 : v);
      break;
    case Kind::Mass:
      if (!facts.have_mass && std::isfinite(v)) {
        log.ball_mass_kg = v;
        facts.have_mass = true;
      }
      break;
    case Kind::Released:
      row.released = !std::isnan(v) && v != 0.0;
      break;
    default:
      break;
  }
}

// The control period: the median time step of the first 10^4 rows, rounded to 1 us.
void estimate_dt(TrialLog& log) {
  if (log.rows.size() < 2) return;
  std::vector<double> d;
  d.reserve(std::min<std::size_t>(log.rows.size() - 1, 10000));
  for (std::size_t i = 1; i < log.rows.size() && d.size() < 10000; ++i) d.push_back(log.rows[i].t_s - log.rows[i - 1].t_s);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double med = d[d.size() / 2];
  if (med > 0.0) log.dt_s = std::max(1e-6, std::round(med * 1e6) / 1e6);
}

}  // namespace

TrialLog read_csv(std::istream& in, const std::string& source) {
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(source, "read failed");
  LineReader lines(text);
  std::string_view line;
  if (!lines.next(line) || trim(line).empty()) throw FileError(source, "empty file (no header line)");
  const CsvHeader header = parse_header(line, source);
  const LogRow proto = prototype_row(header);
  const auto& defs = columns();
  const std::size_t ncols = header.col_def.size();

  TrialLog log;
  LogFacts facts;
  log.t_release_s = 0.0;
  std::vector<std::string_view> fields;
  while (lines.next(line)) {
    if (trim(line).empty() && lines.only_blank_left()) break;  // trailing blank lines
    split(line, fields);
    if (fields.size() != ncols) {
      throw FileError(ErrorSite::at_line(source, lines.line_no()),
                      std::to_string(fields.size()) + " fields, the header has " + std::to_string(ncols));
    }
    LogRow r = proto;
    RowFacts row;
    for (std::size_t c = 0; c < ncols; ++c) {
      if (header.col_def[c] != kIgnored) parse_field(defs[header.col_def[c]], fields[c], source, lines.line_no(), r, row, facts, log);
    }
    if (row.released && !facts.have_release) {
      log.t_release_s = r.t_s;
      facts.have_release = true;
    }
    if (r.safety_locked && !log.safety_lock) {
      log.safety_lock = true;
      log.t_lock_s = r.t_s;
    }
    log.rows.push_back(r);
  }
  if (!log.rows.empty() && !facts.have_release) log.t_release_s = log.rows.front().t_s;
  estimate_dt(log);
  return log;
}

TrialLog read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open");
  return read_csv(in, path.string());
}

}  // namespace imacatch::metrics
