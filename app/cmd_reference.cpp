// `quadtune reference`: sample one of the paper's reference tasks to CSV, so the trajectories
// the controllers see can be plotted and checked without running a simulation.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "app/command_registry.hpp"
#include "app/flag_errors.hpp"
#include "core/enums.hpp"
#include "trajgen/task.hpp"

namespace quadtune::app {
namespace {

struct ReferenceArgs {
  std::string task;
  std::string traj;
  std::string yaw = "shaped";
  double dt = 0.01;  // [s]
  bool velocity_join = false;
};

TaskOptions to_options(const ReferenceArgs& a) {
  TaskOptions o;
  o.kind = parse_flag("--task", a.task, task_kind_table());
  o.traj = parse_flag("--traj", a.traj, traj_mode_table());
  o.yaw = parse_flag("--yaw", a.yaw, yaw_mode_table());
  o.velocity_continuous_join = a.velocity_join;
  return o;
}

// Shortest text that reads back to the same double: the CSV is exact and compact.
void append(std::string& line, double v) {
  v += 0.0;  // -0 (e.g. -A w sin(0)) prints as 0
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, res.ptr);
}

void print_reference(const TaskReference& ref, double dt, std::ostream& out) {
  out << "t,x,y,z,psi,vx,vy,vz,psi_dot,ax,ay,az,psi_ddot,jx,jy,jz,psi_dddot\n";
  const double Ts = ref.duration();
  // Rows at k dt (not accumulated sums); the small slack keeps t = Ts when dt divides Ts
  // but its quotient rounds just below an integer.
  const auto n = static_cast<long long>(std::floor(Ts / dt + 1e-9));
  std::string line;
  for (long long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Reference r = ref.at(t);
    const double cols[] = {t,         r.pos.x(),  r.pos.y(),  r.pos.z(),  r.psi,
                           r.vel.x(), r.vel.y(),  r.vel.z(),  r.psi_dot,  r.acc.x(),
                           r.acc.y(), r.acc.z(),  r.psi_ddot, r.jerk.x(), r.jerk.y(),
                           r.jerk.z(), r.psi_dddot};
    line.clear();
    for (std::size_t i = 0; i < std::size(cols); ++i) {
      if (i > 0) line.push_back(',');
      append(line, cols[i]);
    }
    line.push_back('\n');
    out << line;
  }
  out.flush();
}

const CommandRegistrar register_reference(10, [](Command& root, int& exit_code) {
  auto args = std::make_shared<ReferenceArgs>();
  auto* sub = root.add_subcommand(
      "reference",
      "Print a reference trajectory (the paper's p2p or helix task) as CSV on stdout");
  sub->add_option("--task", args->task,
                  "task: p2p (eq. 52, Ts = 25 s) or helix (eq. 53, Ts = 30 s)")
      ->required()
      ->type_name("p2p|helix");
  sub->add_option("--traj", args->traj,
                  "NT: the raw set points as steps; T: jumps replaced by minimum-jerk quintics")
      ->required()
      ->type_name("NT|T");
  sub->add_option("--yaw", args->yaw,
                  "in T, shape yaw with quintics (shaped) or keep the task's yaw steps (steps); "
                  "NT always uses steps")
      ->capture_default_str()
      ->type_name("shaped|steps");
  sub->add_option("--dt", args->dt, "sample spacing [s]; rows at t = k dt, k = 0 .. floor(Ts/dt)")
      ->capture_default_str()
      ->type_name("SECONDS");
  sub->add_flag("--velocity-continuous-join", args->velocity_join,
                "helix, T: leave the helix with its own velocity and acceleration instead of "
                "from rest");
  sub->footer(
      "Columns: t,x,y,z,psi,vx,vy,vz,psi_dot,ax,ay,az,psi_ddot,jx,jy,jz,psi_dddot (SI, rad).\n"
      "Set-point segments are closed on the right: on p2p NT, t = 5 still gives the first set\n"
      "point. See docs/trajectories.md.");
  sub->callback([args, &exit_code] {
    if (!(std::isfinite(args->dt) && args->dt > 0.0)) {
      std::ostringstream os;
      os << "--dt = " << args->dt << ": must be finite and > 0";
      throw UsageError(os.str());
    }
    const TaskReference ref(to_options(*args));
    print_reference(ref, args->dt, std::cout);
    exit_code = 0;
  });
});

}  // namespace
}  // namespace quadtune::app
