// A user's project: links earol::core and earol::io from the installed package.
#include <cstdio>

#include <earol/core/core.hpp>
#include <earol/io/yaml_reader.hpp>

int main() {
  const earol::Trajectory traj =
      earol::Trajectory::rest_to_rest(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), 1.0);
  earol::io::YamlReader reader = earol::io::YamlReader::from_string("mass_kg: 2.0\n", "inline");
  double mass = 0.0;
  reader.read("mass_kg", mass);
  reader.finish();
  if (mass != 2.0 || (traj.position(1.0) - Eigen::Vector3d(1, 0, 0)).norm() > 1e-12) return 1;
  std::printf("consumer ok (earol %s)\n", earol::kVersion);
  return 0;
}
