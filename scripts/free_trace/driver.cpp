#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <fstream>
#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/stitch/chart.hpp"
using namespace knitsim;
int main(int argc, char** argv) {
  const std::string name = argv[1];
  const int m = std::atoi(argv[2]), n = std::atoi(argv[3]);
  const int maxIt = argc > 4 ? std::atoi(argv[4]) : 50000;
  const LoopParameters loop;
  const StitchPattern pattern(builtinPattern(name));
  FreeRelaxOptions o;
  o.threads = 1;
  o.throwOnFailure = false;
  o.maxIterations = maxIt;
  if (const char* s = std::getenv("FF_NEWTON")) o.newton = std::atoi(s);
  try {
    const auto r = relaxFree(pattern, loop, loop.yarnDiameter, std::nullopt, m, n, o);
    auto j = freeRelaxationToJson(r);
    j.erase("repeat");
    std::cout << j.dump() << "\n";
    // Start too.
    FreeRelaxOptions z = o; z.maxIterations = 0;
    const auto s0 = relaxFree(pattern, loop, loop.yarnDiameter, std::nullopt, m, n, z);
    std::cout << "start width " << s0.width << " height " << s0.height << " bending " << s0.bendingEnergy << "\n";
    if (const char* out = std::getenv("FF_OUT")) {
      std::ofstream f(out);
      for (const auto& row : r.paths) for (const auto& p : row) { for (const auto& q : p.dataPoints) f << q.x() << " " << q.y() << " " << q.z() << " "; f << "\n"; }
    }
  } catch (const std::exception& e) { std::cout << "ERROR " << e.what() << "\n"; return 1; }
}
