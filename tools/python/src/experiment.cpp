// animat.Experiment: one evaluation stepped from Python (scenes::Experiment), with read-only views
// of its state and the inputs a user's own controller writes: the brainstem drive (the plan's
// levels, per segment and side, or per unit) and the motor command in place of the CPG's.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>

#include "animat/neural/walking.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/metrics.hpp"
#include "animat/scenes/salamander.hpp"

namespace animat::python {
namespace {

class PyExperiment {
 public:
  explicit PyExperiment(const scenes::Scene& scene) : exp_(std::make_unique<scenes::Experiment>(scene)) {
    lamprey_ = dynamic_cast<const scenes::LampreyController*>(&exp_->controller());
    salamander_ = dynamic_cast<const scenes::SalamanderController*>(&exp_->controller());
    const auto& s = exp_->scene();
    const auto& d = s.salamander_drive;
    plan_ = neural::SalamanderDrive{s.drive, d.walking, d.walking_asymmetry, d.limb_flexor, d.walking_silent};
    exp_->start();
  }

  scenes::Experiment& exp() { return *exp_; }
  const scenes::Experiment& exp() const { return *exp_; }

  // Steps n times (fewer when the run ends); false once the run is over (duration reached or diverged).
  bool step(long long n) {
    bool more = !done();
    for (long long i = 0; i < n && more; ++i) more = exp_->advance();
    return more;
  }
  bool done() const { return exp_->step_index() >= exp_->total_steps() || diverged(); }
  bool diverged() const { return exp_->mechanics() && exp_->mechanics()->status().diverged; }

  const engine::Mechanics& mechanics() const {
    if (!exp_->mechanics()) throw py::value_error("this scene has no body (body.kind = none)");
    return *exp_->mechanics();
  }
  neural::NetworkState& inputs() {
    neural::NetworkState* s = exp_->network_inputs();
    if (!s) throw py::value_error("this controller has no network");
    return *s;
  }
  const neural::NetworkState& state() const {
    const neural::NetworkState* s = exp_->controller().network_state();
    if (!s) throw py::value_error("this controller has no network");
    return *s;
  }
  // The swimming chain (the lamprey's CPG, or the salamander's swimming part).
  const neural::Cpg& chain() const {
    if (lamprey_) return lamprey_->cpg();
    if (salamander_) return salamander_->cpg().swimming();
    throw py::value_error("this controller has no swimming CPG");
  }

  neural::SalamanderDrive& plan() { return plan_; }
  void apply_plan() {
    if (salamander_) {
      salamander_->cpg().apply_drive(plan_, inputs());
    } else {
      chain().apply_drive(plan_.swimming, inputs());
    }
  }
  bool is_salamander() const { return salamander_ != nullptr; }

 private:
  std::unique_ptr<scenes::Experiment> exp_;
  const scenes::LampreyController* lamprey_ = nullptr;
  const scenes::SalamanderController* salamander_ = nullptr;
  neural::SalamanderDrive plan_;
};

constexpr neural::UnitType kSegmentTypes[] = {neural::UnitType::EIN, neural::UnitType::CIN, neural::UnitType::LIN,
                                              neural::UnitType::MN};
constexpr neural::Side kSides[] = {neural::Side::Left, neural::Side::Right};

py::array_t<double> vector_copy(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<double> as_vector(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

}  // namespace

void bind_experiment(py::module_& m) {
  using E = PyExperiment;
  constexpr auto kDouble = static_cast<py::ssize_t>(sizeof(double));
  py::class_<E, std::shared_ptr<E>>(
      m, "Experiment",
      "One evaluation of a scene, stepped from Python (docs/python.md, \"Stepping\"). Each step is the loop's "
      "sense, neural, actuate and mechanics stages and the record stage: stepped to the end it gives the "
      "metrics and trace of animat.simulate, bit for bit. State arrays are read-only views valid while the "
      "Experiment lives (neuron_outputs, link_poses, link_velocities) or fresh copies (the rest).")
      .def(py::init(
               [](const scenes::Scene& scene, std::optional<double> duration, std::optional<std::string> backend,
                  double max_steps) { return std::make_shared<E>(run_scene(scene, duration, backend, max_steps)); }),
           py::arg("scene"), py::arg("duration") = py::none(), py::arg("backend") = py::none(),
           py::arg("max_steps") = scenes::kDefaultMaxSteps)
      .def("step", &E::step, py::arg("n") = 1, py::call_guard<py::gil_scoped_release>(),
           "Advances n steps of dt (fewer if the run ends first). Returns False once the run is over: "
           "simulation.duration_s reached, or the mechanics diverged.")
      .def(
          "run", [](E& e) { e.step(e.exp().total_steps()); }, py::call_guard<py::gil_scoped_release>(),
          "Steps to the end of the run.")
      .def(
          "metrics", [](const E& e) { return to_python(scenes::metrics_json(e.exp(), e.exp().result())); },
          "metrics.json of the run so far, as a dict.")
      .def(
          "sample",
          [](const E& e) {
            std::vector<double> row;
            e.exp().sample(row);
            return vector_copy(row);
          },
          "The current trace row (the values of columns).")
      .def_property_readonly("columns", [](const E& e) { return e.exp().trace_columns(); })
      .def_property_readonly("scene", [](const E& e) { return e.exp().scene(); })
      .def_property_readonly("time_s", [](const E& e) { return e.exp().time_s(); })
      .def_property_readonly("step_index", [](const E& e) { return e.exp().step_index(); })
      .def_property_readonly("total_steps", [](const E& e) { return e.exp().total_steps(); })
      .def_property_readonly("dt_s", [](const E& e) { return e.exp().scene().simulation.dt_s; })
      .def_property_readonly("done", &E::done)
      .def_property_readonly("diverged", &E::diverged)
      .def_property_readonly("divergence_reason",
                             [](const E& e) { return e.diverged() ? e.mechanics().status().reason : std::string(); })
      .def_property_readonly("closed_loop", [](const E& e) { return e.exp().closed_loop(); })
      // --- the network
      .def_property_readonly(
          "neuron_outputs",
          [](const std::shared_ptr<E>& e) {
            const auto& s = e->state();
            return readonly_view(s.output.data(), {static_cast<py::ssize_t>(s.output.size())}, {kDouble}, py::cast(e));
          },
          "Every unit's output u in [0, 1] (view), in the network's unit order (units lists the blocks).")
      .def_property_readonly(
          "units",
          [](const E& e) {
            py::list out;
            for (const auto& b : e.exp().controller().network()->blocks()) {
              py::dict d;
              d["label"] = b.label;
              d["type"] = std::string(neural::name(b.type));
              d["side"] = b.side == neural::Side::Left ? "left" : "right";
              d["first_unit"] = b.first_unit;
              d["count"] = b.count;
              out.append(d);
            }
            return out;
          },
          "The network's blocks: label, type, side, first_unit and count (position = segment, 0 rostral).")
      .def_property_readonly(
          "mn_outputs",
          [](const E& e) {
            const auto pairs = static_cast<py::ssize_t>(e.exp().controller().mn_pairs());
            py::array_t<double> a({pairs, py::ssize_t{2}});
            e.exp().controller().mn_outputs(std::span<double>(a.mutable_data(), static_cast<std::size_t>(2 * pairs)));
            return a;
          },
          "MN outputs (copy), shape (pairs, 2): [:, 0] left, [:, 1] right; one pair per segment (the salamander "
          "adds one (flexor, extensor) pair per limb).")
      .def_property(
          "unit_drive",
          [](const std::shared_ptr<E>& e) {
            auto& s = e->inputs();
            return py::array_t<double>({static_cast<py::ssize_t>(s.drive.size())}, {kDouble}, s.drive.data(),
                                       py::cast(e));
          },
          [](E& e, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
            auto& s = e.inputs();
            if (static_cast<std::size_t>(a.size()) != s.drive.size())
              throw py::value_error("unit_drive has one value per unit (" + std::to_string(s.drive.size()) + ")");
            std::copy(a.data(), a.data() + a.size(), s.drive.begin());
          },
          "The brainstem drive level reaching each unit (writable view; the unit's drive weight multiplies it). "
          "Takes effect from the next step.")
      .def_property(
          "segment_drive",
          [](E& e) {
            const auto& c = e.chain();
            py::array_t<double> a({static_cast<py::ssize_t>(c.segments()), py::ssize_t{2}});
            auto r = a.mutable_unchecked<2>();
            for (int s = 0; s < c.segments(); ++s)
              for (int side = 0; side < 2; ++side)
                r(s, side) = e.inputs().drive[static_cast<std::size_t>(c.mn(s, kSides[side]))];
            return a;
          },
          [](E& e, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
            const auto& c = e.chain();
            if (a.ndim() != 2 || a.shape(0) != c.segments() || a.shape(1) != 2)
              throw py::value_error("segment_drive has shape (" + std::to_string(c.segments()) +
                                    ", 2): per segment, left and right");
            auto r = a.unchecked<2>();
            auto& drive = e.inputs().drive;
            for (int s = 0; s < c.segments(); ++s)
              for (int side = 0; side < 2; ++side) {
                if (!std::isfinite(r(s, side))) throw py::value_error("segment_drive must be finite");
                for (auto t : kSegmentTypes) drive[static_cast<std::size_t>(c.unit(t, kSides[side], s))] = r(s, side);
              }
          },
          "The swimming chain's brainstem drive level per segment and side, shape (segments, 2) (copy; assign to "
          "set the EIN, CIN, LIN and MN of each). Takes effect from the next step.")
      .def(
          "set_drive",
          [](E& e, std::optional<double> global, std::optional<double> extra, std::optional<int> extra_segments,
             std::optional<double> asymmetry, std::optional<double> walking, std::optional<double> walking_asymmetry,
             std::optional<double> limb_flexor, std::optional<bool> walking_silent) {
            const bool walking_keys = walking || walking_asymmetry || limb_flexor || walking_silent;
            if (walking_keys && !e.is_salamander())
              throw py::value_error(
                  "walking, walking_asymmetry, limb_flexor and walking_silent need the salamander controller");
            auto p = e.plan();
            if (global) p.swimming.global = *global;
            if (extra) p.swimming.extra = *extra;
            if (extra_segments) p.swimming.extra_segments = *extra_segments;
            if (asymmetry) p.swimming.asymmetry = *asymmetry;
            if (walking) p.walking = *walking;
            if (walking_asymmetry) p.walking_asymmetry = *walking_asymmetry;
            if (limb_flexor) p.limb_flexor = *limb_flexor;
            if (walking_silent) p.walking_silent = *walking_silent;
            const auto before = e.plan();
            e.plan() = p;
            try {
              e.apply_plan();
            } catch (const std::invalid_argument& err) {
              e.plan() = before;
              throw py::value_error(err.what());
            }
          },
          py::kw_only(), py::arg("global_") = py::none(), py::arg("extra") = py::none(),
          py::arg("extra_segments") = py::none(), py::arg("asymmetry") = py::none(), py::arg("walking") = py::none(),
          py::arg("walking_asymmetry") = py::none(), py::arg("limb_flexor") = py::none(),
          py::arg("walking_silent") = py::none(),
          "Replaces the brainstem drive plan (the drive.* keys; those not given keep their current level) from "
          "the next step on. The salamander's take the walking pathway too. A scene's drive switch "
          "(drive.switch_time_s) still applies its after_switch plan when its time comes.")
      .def_property_readonly(
          "drive",
          [](E& e) {
            const auto& p = e.plan();
            py::dict d;
            d["global"] = p.swimming.global;
            d["extra"] = p.swimming.extra;
            d["extra_segments"] = p.swimming.extra_segments;
            d["asymmetry"] = p.swimming.asymmetry;
            if (e.is_salamander()) {
              d["walking"] = p.walking;
              d["walking_asymmetry"] = p.walking_asymmetry;
              d["limb_flexor"] = p.limb_flexor;
              d["walking_silent"] = p.walking_silent;
            }
            return d;
          },
          "The drive plan last set (the scene's, until set_drive).")
      // --- the body
      .def_property_readonly(
          "link_poses",
          [](const std::shared_ptr<E>& e) {
            const auto& p = e->mechanics().link_poses();
            return readonly_view(&p.data()->x_m, {static_cast<py::ssize_t>(p.size()), 3},
                                 {static_cast<py::ssize_t>(sizeof(engine::Pose2)), kDouble}, py::cast(e));
          },
          "Every link's centre and heading (view), shape (links, 3): x_m, y_m, theta_rad; head first.")
      .def_property_readonly(
          "link_velocities",
          [](const std::shared_ptr<E>& e) {
            const auto& v = e->mechanics().link_velocities();
            return readonly_view(&v.data()->vx_m_s, {static_cast<py::ssize_t>(v.size()), 3},
                                 {static_cast<py::ssize_t>(sizeof(engine::Twist2)), kDouble}, py::cast(e));
          },
          "Every link's velocity (view), shape (links, 3): vx_m_s, vy_m_s, omega_rad_s, world frame.")
      .def_property_readonly(
          "joint_angles",
          [](const E& e) {
            std::vector<double> v;
            e.mechanics().joint_angles(v);
            return vector_copy(v);
          },
          "Every Body joint's angle, rad (trunk joints, then limb joints).")
      .def_property_readonly(
          "joint_rates",
          [](const E& e) {
            std::vector<double> v;
            e.mechanics().joint_rates(v);
            return vector_copy(v);
          },
          "Every Body joint's rate, rad/s.")
      .def_property_readonly("trunk_joints", [](const E& e) { return e.mechanics().body().trunk_joint_count; })
      .def_property_readonly(
          "stance",
          [](const E& e) {
            const int n = e.mechanics().body().limb_count();
            py::array_t<bool> a(n);
            for (int k = 0; k < n; ++k) a.mutable_at(k) = e.mechanics().foot_pinned(k);
            return a;
          },
          "Per limb, whether its foot is pinned to the ground (the contacts).")
      .def_property_readonly(
          "link_masses",
          [](const E& e) {
            std::vector<double> v;
            for (const auto& l : e.mechanics().body().links) v.push_back(l.mass_kg);
            return vector_copy(v);
          },
          "Every link's mass, kg.")
      .def_property_readonly(
          "torques",
          [](const E& e) {
            const auto* p = e.exp().plant();
            if (!p) throw py::value_error("this scene has no body (body.kind = none)");
            return vector_copy(p->actuation.torque_nm);
          },
          "The joint torques of the last step, N·m (Body::joints order).")
      .def_property_readonly(
          "motor_command",
          [](const E& e) {
            const auto* p = e.exp().plant();
            if (!p) throw py::value_error("this scene has no body (body.kind = none)");
            py::array_t<double> a({static_cast<py::ssize_t>(p->m_left.size()), py::ssize_t{2}});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t j = 0; j < p->m_left.size(); ++j) {
              r(static_cast<py::ssize_t>(j), 0) = p->m_left[j];
              r(static_cast<py::ssize_t>(j), 1) = p->m_right[j];
            }
            return a;
          },
          "The motor command of the last step, shape (joints, 2): left, right MN output per Body joint.")
      .def(
          "override_motor",
          [](E& e, const py::array_t<double, py::array::c_style | py::array::forcecast>& left,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& right) {
            try {
              e.exp().override_motor(as_vector(left), as_vector(right));
            } catch (const std::invalid_argument& err) {
              throw py::value_error(err.what());
            }
          },
          py::arg("left"), py::arg("right"),
          "Drives the body with this motor command (MN outputs in [0, 1], one per Body joint and side) instead "
          "of the CPG's, every step until clear_motor_override(); the network still runs.")
      .def("clear_motor_override", [](E& e) { e.exp().clear_motor_override(); })
      .def_property_readonly("motor_overridden", [](const E& e) { return e.exp().motor_overridden(); });
}

}  // namespace animat::python
