// imacatch.DenseQp and imacatch.HierarchicalQp (src/qp): numpy in, numpy out, the solver's own
// statuses. The GIL is released during every solve.
//
// Copies: H and A are read in place when they are Fortran-ordered float64 arrays
// (np.asfortranarray), vectors when they are contiguous float64; other arrays are converted once
// per call (arrays.hpp, FArray). Results (x, multipliers) are returned as new arrays: the
// solver overwrites its own on the next solve.
#include "arrays.hpp"
#include "bindings.hpp"

#include "imacatch/qp/dense_qp.hpp"
#include "imacatch/qp/hqp.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>

namespace imacatch::python {

namespace {

using Matrix = Eigen::Ref<const Eigen::MatrixXd>;
using Vector = Eigen::Ref<const Eigen::VectorXd>;

void bind_status(py::module_& m) {
  py::enum_<qp::Status>(m, "QpStatus", "Result of a QP solve (src/qp/status.hpp)")
      .value("optimal", qp::Status::optimal)
      .value("infeasible", qp::Status::infeasible)
      .value("iteration_limit", qp::Status::iteration_limit)
      .value("non_convex", qp::Status::non_convex)
      .value("unbounded", qp::Status::unbounded)
      .value("ill_conditioned", qp::Status::ill_conditioned)
      .value("invalid_input", qp::Status::invalid_input)
      .value("not_solved", qp::Status::not_solved);
  py::enum_<qp::Active>(m, "Active", "Which side of a bound or row is in DenseQp's working set")
      .value("inactive", qp::Active::inactive)
      .value("lower", qp::Active::lower)
      .value("upper", qp::Active::upper)
      .value("equality", qp::Active::equality);
  py::class_<qp::Info>(m, "QpInfo", "Information about the last solve")
      .def_readonly("status", &qp::Info::status)
      .def_readonly("iterations", &qp::Info::iterations)
      .def_readonly("refinements", &qp::Info::refinements)
      .def_readonly("regularized", &qp::Info::regularized)
      .def_readonly("polished", &qp::Info::polished)
      .def_readonly("polish_attempts", &qp::Info::polish_attempts)
      .def_readonly("restarts", &qp::Info::restarts)
      .def_readonly("interior_point", &qp::Info::interior_point)
      .def_readonly("ipm_iterations", &qp::Info::ipm_iterations)
      .def_readonly("prox_weight", &qp::Info::prox_weight)
      .def_readonly("primal_residual", &qp::Info::primal_residual)
      .def_readonly("dual_residual", &qp::Info::dual_residual)
      .def_readonly("dual_sign_residual", &qp::Info::dual_sign_residual)
      .def_readonly("duality_gap", &qp::Info::duality_gap)
      .def_readonly("objective", &qp::Info::objective)
      .def_readonly("solve_time_s", &qp::Info::solve_time_s);
}

void bind_settings(py::module_& m) {
  py::class_<qp::DenseQpSettings>(m, "DenseQpSettings", "DenseQp's settings (src/qp/dense_qp.hpp)")
      .def(py::init<>())
      .def_readwrite("max_iter", &qp::DenseQpSettings::max_iter)
      .def_readwrite("max_refine", &qp::DenseQpSettings::max_refine)
      .def_readwrite("eps_reg", &qp::DenseQpSettings::eps_reg)
      .def_readwrite("eps_start", &qp::DenseQpSettings::eps_start)
      .def_readwrite("eps_min", &qp::DenseQpSettings::eps_min)
      .def_readwrite("pd_tol", &qp::DenseQpSettings::pd_tol)
      .def_readwrite("stat_tol", &qp::DenseQpSettings::stat_tol)
      .def_readwrite("x_tol", &qp::DenseQpSettings::x_tol)
      .def_readwrite("feas_tol", &qp::DenseQpSettings::feas_tol)
      .def_readwrite("infeas_tol", &qp::DenseQpSettings::infeas_tol)
      .def_readwrite("dep_tol", &qp::DenseQpSettings::dep_tol)
      .def_readwrite("cert_tol", &qp::DenseQpSettings::cert_tol)
      .def_readwrite("verify_tol", &qp::DenseQpSettings::verify_tol)
      .def_readwrite("verify_always", &qp::DenseQpSettings::verify_always)
      .def_readwrite("polish", &qp::DenseQpSettings::polish)
      .def_readwrite("polish_tol", &qp::DenseQpSettings::polish_tol)
      .def_readwrite("polish_steps", &qp::DenseQpSettings::polish_steps)
      .def_readwrite("warm_start", &qp::DenseQpSettings::warm_start);
}

// min 1/2 x'Hx + g'x s.t. lb <= x <= ub, bl <= A x <= bu on an external problem; a missing bound
// or row set is unbounded / empty (the solver's own unbounded data of its capacity).
qp::Status solve_dense(qp::DenseQp& solver, const FArray& H_in, const FArray& g_in, const OptArray& lb_in,
                       const OptArray& ub_in, const OptArray& A_in, const OptArray& bl_in, const OptArray& bu_in,
                       bool h_changed, bool a_changed) {
  const char* where = "DenseQp.solve";
  const Matrix H = as_matrix(H_in, where, "H");
  const Eigen::Index n = H.rows();
  if (n < 1 || n > solver.n()) {
    throw std::invalid_argument(std::string(where) + ": H has " + std::to_string(n) +
                                " rows, expected 1 .. the capacity n = " + std::to_string(solver.n()));
  }
  require_shape(where, "H", H, n, n);
  const Vector g = as_vector(g_in, where, "g");
  require_size(where, "g", g.size(), n);
  if (A_in && (!bl_in || !bu_in)) throw std::invalid_argument(std::string(where) + ": A needs bl and bu");
  if (!A_in && (bl_in || bu_in)) throw std::invalid_argument(std::string(where) + ": bl / bu given without A");
  const qp::DenseQp& own = solver;  // its owned data: unbounded bounds of the capacity (nobody writes them here)
  const Eigen::MatrixXd no_rows(0, n);
  const Matrix A = A_in ? Matrix(as_matrix(*A_in, where, "A")) : Matrix(no_rows);
  const Eigen::Index m = A.rows();
  if (m > solver.m()) {
    throw std::invalid_argument(std::string(where) + ": A has " + std::to_string(m) +
                                " rows, more than the capacity m = " + std::to_string(solver.m()));
  }
  require_shape(where, "A", A, m, n);
  auto vector_or = [&](const OptArray& v, const char* name, Eigen::Index size, const Eigen::VectorXd& unbounded) {
    if (!v) return Vector(unbounded.head(size));
    const Vector out = as_vector(*v, where, name);
    require_size(where, name, out.size(), size);
    return out;
  };
  const qp::QpView view{H,
                        g,
                        vector_or(lb_in, "lb", n, own.lb()),
                        vector_or(ub_in, "ub", n, own.ub()),
                        A,
                        vector_or(bl_in, "bl", m, own.bl()),
                        vector_or(bu_in, "bu", m, own.bu())};
  qp::DenseQp::Changes changes;
  changes.H = h_changed;
  changes.A = a_changed;
  const py::gil_scoped_release nogil;
  return solver.solve(view, changes);
}

void bind_dense_qp(py::module_& m) {
  py::class_<qp::DenseQp>(m, "DenseQp",
                          "Dense convex QP, min 1/2 x'Hx + g'x s.t. lb <= x <= ub, bl <= A x <= bu "
                          "(Goldfarb-Idnani dual active set; src/qp/dense_qp.hpp)")
      .def(py::init<int, int, const qp::DenseQpSettings&>(), py::arg("n"), py::arg("m") = 0,
           py::arg("settings") = qp::DenseQpSettings{},
           "Workspace for problems up to n variables and m rows (allocated here, never in solve)")
      .def("resize", &qp::DenseQp::resize, py::arg("n"), py::arg("m"), "New capacity; forgets the warm start")
      .def_property_readonly("n", &qp::DenseQp::n, "capacity: variables")
      .def_property_readonly("m", &qp::DenseQp::m, "capacity: rows")
      .def_property(
          "settings", [](const qp::DenseQp& s) { return s.settings(); },
          [](qp::DenseQp& s, const qp::DenseQpSettings& v) { s.settings() = v; })
      .def("solve", &solve_dense, py::arg("H"), py::arg("g"), py::arg("lb") = py::none(), py::arg("ub") = py::none(),
           py::arg("A") = py::none(), py::arg("bl") = py::none(), py::arg("bu") = py::none(),
           py::arg("h_changed") = true, py::arg("a_changed") = true,
           "Solves; returns the QpStatus. h_changed=False reuses the last factorisation (H unchanged), "
           "a_changed=False the row norms (A unchanged). The working set of the last solve warm-starts this one.")
      .def("reset_warm_start", &qp::DenseQp::reset_warm_start)
      .def_property_readonly("x", [](const qp::DenseQp& s) { return Eigen::VectorXd(s.x()); })
      .def_property_readonly("y_bounds", [](const qp::DenseQp& s) { return Eigen::VectorXd(s.y_bounds()); },
                             "bound multipliers (OSQP sign: H x + g + y_bounds + A' y_rows = 0)")
      .def_property_readonly("y_rows", [](const qp::DenseQp& s) { return Eigen::VectorXd(s.y_rows()); })
      .def("active", &qp::DenseQp::active, py::arg("k"), "working set: k < n is bound k, n + i is row i")
      .def_property_readonly("active_count", &qp::DenseQp::active_count)
      .def_property_readonly("info", &qp::DenseQp::info)
      .def_property_readonly("status", [](const qp::DenseQp& s) { return s.info().status; });
}

// --- HierarchicalQp: the stack is built once (add_level with its rows, then setup), updated per tick.

qp::HqpLevel& level_at(qp::HierarchicalQp& h, int k) {
  if (k < 0 || k >= h.levels())
    throw std::invalid_argument("HierarchicalQp: level " + std::to_string(k) + " out of range (0 .. " +
                                std::to_string(h.levels() - 1) + ")");
  return h.level(k);
}

int add_level(qp::HierarchicalQp& h, const std::string& name, const OptArray& A, const OptArray& b,
              const OptArray& C, const OptArray& lo, const OptArray& hi, std::optional<double> regularisation) {
  const char* where = "HierarchicalQp.add_level";
  if (A.has_value() != b.has_value()) throw std::invalid_argument(std::string(where) + ": A and b go together");
  if (C.has_value() != lo.has_value() || C.has_value() != hi.has_value())
    throw std::invalid_argument(std::string(where) + ": C, lo and hi go together");
  if (!A && !C && !regularisation)
    throw std::invalid_argument(std::string(where) + ": a level needs A/b, C/lo/hi or regularisation");
  const Eigen::Index n = h.lb().size();
  std::optional<Matrix> task_A, ineq_C;
  if (A) {
    task_A.emplace(as_matrix(*A, where, "A"));
    require_shape(where, "A", *task_A, task_A->rows(), n);
    require_size(where, "b", as_vector(*b, where, "b").size(), task_A->rows());
  }
  if (C) {
    ineq_C.emplace(as_matrix(*C, where, "C"));
    require_shape(where, "C", *ineq_C, ineq_C->rows(), n);
    require_size(where, "lo", as_vector(*lo, where, "lo").size(), ineq_C->rows());
    require_size(where, "hi", as_vector(*hi, where, "hi").size(), ineq_C->rows());
  }
  qp::HqpLevel& level = h.add_level(name);
  if (A) level.task(*task_A, as_vector(*b, where, "b"));
  if (C) level.inequality(*ineq_C, as_vector(*lo, where, "lo"), as_vector(*hi, where, "hi"));
  if (regularisation) level.regularisation(*regularisation);
  return h.levels() - 1;
}

// Copies a given matrix / vector argument into the stack's data of fixed shape.
void assign_matrix(Eigen::MatrixXd& to, const OptArray& from, const char* where, const char* name) {
  if (!from) return;
  const auto M = as_matrix(*from, where, name);
  require_shape(where, name, M, to.rows(), to.cols());
  to = M;
}

void assign_vector(Eigen::VectorXd& to, const OptArray& from, const char* where, const char* name) {
  if (!from) return;
  const auto v = as_vector(*from, where, name);
  require_size(where, name, v.size(), to.size());
  to = v;
}

// Per-tick data of level k (sizes fixed by add_level).
void update_level(qp::HierarchicalQp& h, int k, const OptArray& A, const OptArray& b, const OptArray& C,
                  const OptArray& lo, const OptArray& hi) {
  const char* where = "HierarchicalQp.update_level";
  qp::HqpLevel& level = level_at(h, k);
  assign_matrix(level.A(), A, where, "A");
  assign_vector(level.b(), b, where, "b");
  assign_matrix(level.C(), C, where, "C");
  assign_vector(level.lo(), lo, where, "lo");
  assign_vector(level.hi(), hi, where, "hi");
}

void set_bounds(qp::HierarchicalQp& h, const FArray& lb, const FArray& ub) {
  assign_vector(h.lb(), lb, "HierarchicalQp.set_bounds", "lb");
  assign_vector(h.ub(), ub, "HierarchicalQp.set_bounds", "ub");
}

void set_constraints(qp::HierarchicalQp& h, const FArray& C, const FArray& cl, const FArray& cu) {
  const char* where = "HierarchicalQp.set_constraints";
  assign_matrix(h.C(), C, where, "C");
  assign_vector(h.cl(), cl, where, "cl");
  assign_vector(h.cu(), cu, where, "cu");
}

void bind_hqp(py::module_& m) {
  py::class_<qp::HqpInfo>(m, "HqpInfo", "Information about the last HierarchicalQp solve")
      .def_readonly("status", &qp::HqpInfo::status)
      .def_readonly("failed_level", &qp::HqpInfo::failed_level)
      .def_readonly("iterations", &qp::HqpInfo::iterations)
      .def_readonly("solve_time_s", &qp::HqpInfo::solve_time_s);
  py::class_<qp::HierarchicalQp>(m, "HierarchicalQp",
                                 "Strict-priority hierarchical QP (stack of tasks; src/qp/hqp.hpp). Build: "
                                 "add_level(...) highest priority first, then setup(); per tick: update_level, solve")
      .def(py::init([](int n, int m_shared, std::optional<qp::DenseQpSettings> s) {
             if (n < 1) throw std::invalid_argument("HierarchicalQp: n = " + std::to_string(n) + ", expected >= 1");
             if (m_shared < 0) throw std::invalid_argument("HierarchicalQp: m_shared = " + std::to_string(m_shared) + " < 0");
             return std::make_unique<qp::HierarchicalQp>(n, m_shared, s ? *s : qp::hqp_settings());
           }),
           py::arg("n"), py::arg("m_shared") = 0, py::arg("settings") = py::none())
      .def("add_level", &add_level, py::arg("name"), py::arg("A") = py::none(), py::arg("b") = py::none(),
           py::arg("C") = py::none(), py::arg("lo") = py::none(), py::arg("hi") = py::none(),
           py::arg("regularisation") = py::none(),
           "Appends a level (lower priority than the previous): task |A x - b|^2, inequality lo <= C x <= hi, "
           "and/or regularisation weight * |x|^2; returns its index")
      .def("setup", &qp::HierarchicalQp::setup, "allocates every level's QP; after the last add_level")
      .def("update_level", &update_level, py::arg("k"), py::arg("A") = py::none(), py::arg("b") = py::none(),
           py::arg("C") = py::none(), py::arg("lo") = py::none(), py::arg("hi") = py::none())
      .def("set_bounds", &set_bounds, py::arg("lb"), py::arg("ub"))
      .def("set_constraints", &set_constraints, py::arg("C"), py::arg("cl"), py::arg("cu"))
      .def("solve",
           [](qp::HierarchicalQp& h) {
             const py::gil_scoped_release nogil;
             return h.solve();
           })
      .def("reset_warm_start", &qp::HierarchicalQp::reset_warm_start)
      .def_property_readonly("levels", &qp::HierarchicalQp::levels)
      .def_property_readonly("x", [](const qp::HierarchicalQp& h) { return Eigen::VectorXd(h.x()); })
      .def_property_readonly("info", &qp::HierarchicalQp::info)
      .def("residual", [](qp::HierarchicalQp& h, int k) { return Eigen::VectorXd(level_at(h, k).residual()); },
           py::arg("k"), "level k's optimal task residual A x - b")
      .def("slack", [](qp::HierarchicalQp& h, int k) { return Eigen::VectorXd(level_at(h, k).slack()); },
           py::arg("k"), "level k's optimal inequality slack")
      .def("level_name", [](qp::HierarchicalQp& h, int k) { return level_at(h, k).name(); }, py::arg("k"));
}

}  // namespace

void bind_qp(py::module_& m) {
  bind_status(m);
  bind_settings(m);
  bind_dense_qp(m);
  bind_hqp(m);
}

}  // namespace imacatch::python
