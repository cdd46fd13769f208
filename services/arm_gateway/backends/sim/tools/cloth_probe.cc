// Cloth probe (issue 16, task h): does a MuJoCo 2.2.2 composite cloth lie stable on the table, and fold when
// its two near corners are carried together onto its two far corners? A standalone world (a plane, a
// `<composite type="cloth">` grid of spheres, two mocap bodies standing in for the suction cups, welded to
// the near corner bodies), no arms. Prints the settled corners, the corner-to-corner distances after the
// fold, how long the cloth takes to come to rest after the release, and the simulated seconds per wall
// second. Usage: exs2d_arm_gateway_sim_cloth_probe [count=9] [spacing_m=0.035] [timestep_s=0.002]
// [joint_damping=0.001]. What it printed is in ../README.md ("Cloth probe").
#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 9;
  const double spacing = argc > 2 ? std::atof(argv[2]) : 0.035;
  const double timestep = argc > 3 ? std::atof(argv[3]) : 0.002;
  const double damping = argc > 4 ? std::atof(argv[4]) : 0.001;
  if (n < 3 || n > 25 || !(spacing > 0.0) || !(timestep > 0.0) || !(damping >= 0.0)) {
    std::fprintf(stderr, "usage: %s [count 3..25] [spacing_m > 0] [timestep_s > 0] [joint_damping >= 0]\n",
                 argv[0]);
    return 2;
  }
  const int c = n / 2;
  char xml[4096];
  std::snprintf(xml, sizeof xml, R"(<mujoco>
  <option timestep="%g" solver="CG" tolerance="1e-6" integrator="Euler" cone="elliptic"/>
  <size nconmax="600" njmax="3000" nstack="3000000"/>
  <worldbody>
    <geom name="table" type="plane" size="1 1 0.1"/>
    <body name="cupL" mocap="true" pos="0.3 0.3 0.2"><geom type="box" size="0.01 0.01 0.005" contype="0" conaffinity="0"/></body>
    <body name="cupR" mocap="true" pos="0.3 -0.3 0.2"><geom type="box" size="0.01 0.01 0.005" contype="0" conaffinity="0"/></body>
    <body name="B%d_%d" pos="0.3 0 0.01">
      <freejoint/>
      <composite type="cloth" count="%d %d 1" spacing="%g" flatinertia="0.01">
        <joint kind="main" damping="%g"/>
        <geom type="sphere" size="0.008" rgba=".8 .2 .1 1" mass="0.002" friction="1 0.005 0.0001"/>
      </composite>
    </body>
  </worldbody>
  <equality>
    <weld name="wL" body1="cupL" body2="B0_0" active="false" solref="0.01 1"/>
    <weld name="wR" body1="cupR" body2="B0_%d" active="false" solref="0.01 1"/>
  </equality>
</mujoco>)",
                timestep, c, c, n, n, spacing, damping, n - 1);
  char error[1000] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "cloth.xml", static_cast<int>(std::strlen(xml)));
  const int file = mj_findFileVFS(&vfs, "cloth.xml");
  std::memcpy(vfs.filedata[file], xml, std::strlen(xml));
  mjModel* m = mj_loadXML("cloth.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (m == nullptr) {
    std::fprintf(stderr, "load failed: %s\n", error);
    return 1;
  }
  mjData* d = mj_makeData(m);
  auto body = [&](const std::string& name) { return mj_name2id(m, mjOBJ_BODY, name.c_str()); };
  const std::string last = std::to_string(n - 1);
  const int near_a = body("B0_0"), near_b = body("B0_" + last), far_a = body("B" + last + "_0"),
            far_b = body("B" + last + "_" + last);
  std::printf("cloth %dx%d, %.3f m spacing: %d bodies, %d dofs, %d tendons, %d equalities\n", n, n, spacing,
              m->nbody, m->nv, m->ntendon, m->neq);
  auto speed = [&]() {
    double v = 0.0;
    for (int b = 1; b < m->nbody; ++b) {
      mjtNum vel[6];
      mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);
      v = std::fmax(v, std::sqrt(vel[3] * vel[3] + vel[4] * vel[4] + vel[5] * vel[5]));
    }
    return v;
  };
  auto distance = [&](int p, int q) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += std::pow(d->xpos[3 * p + k] - d->xpos[3 * q + k], 2);
    return std::sqrt(s);
  };
  const auto wall_start = std::chrono::steady_clock::now();
  while (d->time < 2.0) mj_step(m, d);
  std::printf(
      "settled 2 s on the table: fastest body %.4f m/s, corners at z %.4f %.4f %.4f %.4f m, %d contacts\n",
      speed(), d->xpos[3 * near_a + 2], d->xpos[3 * near_b + 2], d->xpos[3 * far_a + 2],
      d->xpos[3 * far_b + 2], d->ncon);
  // Grip both near corners, carry them over 3 s along an 8 cm arc onto the far corners (1.5 cm above).
  const int cup_a = m->body_mocapid[body("cupL")], cup_b = m->body_mocapid[body("cupR")];
  double a[3], b[3], fa[3], fb[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = d->xpos[3 * near_a + k];
    b[k] = d->xpos[3 * near_b + k];
    fa[k] = d->xpos[3 * far_a + k];
    fb[k] = d->xpos[3 * far_b + k];
    d->mocap_pos[3 * cup_a + k] = a[k];
    d->mocap_pos[3 * cup_b + k] = b[k];
  }
  const int welds[2] = {mj_name2id(m, mjOBJ_EQUALITY, "wL"), mj_name2id(m, mjOBJ_EQUALITY, "wR")};
  for (int w : welds) {
    mjtNum* e = m->eq_data + w * mjNEQDATA;
    for (int k = 0; k < 11; ++k) e[k] = 0.0;
    e[6] = 1.0;
    e[10] = 1.0;
    m->eq_active[w] = 1;
  }
  const double fold_s = 3.0, start = d->time;
  while (d->time < start + fold_s) {
    const double s = (d->time - start) / fold_s;
    const double h = 0.08 * std::sin(M_PI * s) + 0.015 * s;
    for (int k = 0; k < 2; ++k) {
      d->mocap_pos[3 * cup_a + k] = a[k] + s * (fa[k] - a[k]);
      d->mocap_pos[3 * cup_b + k] = b[k] + s * (fb[k] - b[k]);
    }
    d->mocap_pos[3 * cup_a + 2] = a[2] + h;
    d->mocap_pos[3 * cup_b + 2] = b[2] + h;
    mj_step(m, d);
    if (!std::isfinite(d->qacc[0])) {
      std::printf("diverged at t = %.3f s\n", d->time);
      return 1;
    }
  }
  for (int w : welds) m->eq_active[w] = 0;
  const double release = d->time;
  double rest_since = -1.0;
  while (d->time < release + 4.0) {
    mj_step(m, d);
    const double v = speed();
    if (v >= 0.005) rest_since = -1.0;
    if (v < 0.005 && rest_since < 0.0) rest_since = d->time - release;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::printf(
      "folded: near-to-far corner distances %.4f and %.4f m; fastest body %.4f m/s 4 s after the release; "
      "every body under 5 mm/s from %.2f s after the release on\n",
      distance(near_a, far_a), distance(near_b, far_b), speed(), rest_since);
  std::printf("%.1f simulated s in %.2f wall s: %.1f simulated s per wall s\n", d->time, wall,
              d->time / wall);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
