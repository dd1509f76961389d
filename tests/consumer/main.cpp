// A robot program's use of the engine, built against the installed package:
// open a source, run every frame through adhuc::Pipeline with the shipped
// activity model, print each person's activity as it changes.
//   consumer SOURCE MODEL [FRAMES]
// SOURCE: anything `adhuc` takes (sim:paper:7, a .pcd, an ARMI dataset, ...).
// Prints "frame N: K people" per frame and, at the end, "people: K" with the
// most people in view in one frame; exit 0, or 1 with the error.
#include <adhuc/adhuc.hpp>

#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: consumer SOURCE MODEL [FRAMES]\n";
    return 64;
  }
  try {
    auto backend = adhuc::makeBackend(adhuc::DeviceSelection::fromEnvironment());
    const auto model = adhuc::recognition::ActivityModel::load(argv[2]);
    const long long maxFrames = argc > 3 ? std::atoll(argv[3]) : -1;
    std::size_t most = 0;
    for (const auto& sequence : adhuc::openSequences(argv[1])) {
      adhuc::PipelineParameters parameters;
      parameters.sourceFrames = sequence.frames;  // one point cloud reports at once
      adhuc::Pipeline pipeline(model, *backend, parameters);
      auto source = sequence.open();
      std::map<int, std::string> said;  // each person's last printed activity
      for (long long n = 0; maxFrames < 0 || n < maxFrames; ++n) {
        const auto frame = source->next();
        if (!frame) break;
        const adhuc::FrameResult result = pipeline.process(*frame);
        std::cout << "frame " << result.frame << ": " << result.regions.size() << " people\n";
        most = std::max(most, result.regions.size());
        for (const auto& person : result.people) {
          if (!person.activity || person.activity->label.empty()) continue;
          if (said[person.id] == person.activity->label) continue;
          said[person.id] = person.activity->label;
          std::cout << "  person " << person.id << " at " << person.position[2] << " m: "
                    << person.activity->label << "\n";
        }
      }
    }
    std::cout << "people: " << most << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "consumer: " << e.what() << "\n";
    return 1;
  }
}
