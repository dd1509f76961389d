// adhuc sim: stream, write or picture simulated Simon Says scenes.
#include <chrono>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"

namespace adhuc::cli {

namespace {

cv::Mat colorImage(const RgbdFrame& f) {
  cv::Mat m(f.color.height(), f.color.width(), CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const Rgb8 p = f.color.at(x, y);
      m.at<cv::Vec3b>(y, x) = {p.b, p.g, p.r};
    }
  return m;
}

cv::Mat depthImage(const RgbdFrame& f) {
  cv::Mat g(f.depthM.height(), f.depthM.width(), CV_8UC1);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      const float z = f.depthM.at(x, y);
      g.at<std::uint8_t>(y, x) =
          z > 0 ? std::uint8_t(std::clamp(255.0 - (z - 0.5) / 7.5 * 255.0, 1.0, 255.0)) : 0;
    }
  cv::Mat c;
  cv::applyColorMap(g, c, cv::COLORMAP_TURBO);
  c.setTo(cv::Scalar(0, 0, 0), g == 0);  // no reading: black
  return c;
}

void drawTruth(cv::Mat& img, const RgbdFrame& f) {
  if (!f.truth) return;
  for (const auto& p : *f.truth) {
    const cv::Scalar col((p.id * 97) % 255, (p.id * 57 + 80) % 255, (p.id * 151 + 40) % 255);
    cv::rectangle(img, cv::Rect(p.box.x, p.box.y, p.box.width, p.box.height), col, 2);
    std::ostringstream s;
    s.precision(2);
    s << "#" << p.id << " z=" << std::fixed << p.center[2] << "m";
    if (p.visible) s << " vis " << *p.visible;
    cv::putText(img, s.str(), {p.box.x + 2, std::max(12, p.box.y - 4)}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, col, 1);
  }
}

}  // namespace

int cmdSim(const std::vector<std::string>& args) {
  std::string preset = "paper", out, preview, bagOut;
  std::uint64_t seed = 1;
  bool benchmark = false, presetGiven = false, seedGiven = false, previewFramesGiven = false;
  std::vector<std::int64_t> previewFrames = {15, 75, 135};
  std::vector<std::function<void(sim::SimConfig&)>> edits;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) usageError("sim: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--preset")
      preset = value(), presetGiven = true;
    else if (a == "--seed")
      seed = parseNumber(a, value(), 0, kNoLimit), seedGiven = true;
    else if (a == "--out")
      out = value();
    else if (a == "--bag")
      bagOut = value();
    else if (a == "--benchmark")
      benchmark = true;
    else if (a == "--preview")
      preview = value();
    else if (a == "--preview-frames") {
      previewFrames.clear();
      previewFramesGiven = true;
      std::stringstream ss(value());
      for (std::string t; std::getline(ss, t, ',');)
        previewFrames.push_back(std::int64_t(parseNumber(a, t, 0, kMaxFrames)));
    } else if (a == "--players") {
      const int n = int(parseNumber(a, value(), 0, 8));  // 0: 2-3 by seed
      edits.push_back([n](sim::SimConfig& c) { c.players = n; });
    } else if (a == "--rounds") {
      const int n = int(parseNumber(a, value(), 1, 1000));
      edits.push_back([n](sim::SimConfig& c) { c.rounds = n; });
    } else if (a == "--no-screens")
      edits.push_back([](sim::SimConfig& c) { c.dynamicBackground = false; });
    else if (a == "--no-robot")
      edits.push_back([](sim::SimConfig& c) { c.robotObstacle = false; });
    else if (a == "--no-furniture")
      edits.push_back([](sim::SimConfig& c) { c.furniture = false; });
    else if (a == "--no-illumination-change")
      edits.push_back([](sim::SimConfig& c) { c.illuminationChange = false; });
    else if (a == "--static-camera")
      edits.push_back([](sim::SimConfig& c) { c.cameraPanDeg = c.cameraMoveM = 0; });
    else if (a == "--no-sensor-noise")
      edits.push_back([](sim::SimConfig& c) { c.sensorNoise = false; });
    else if (a == "--player-occlusion")
      edits.push_back([](sim::SimConfig& c) { c.playerOcclusion = true; });
    else if (a == "--contact") {
      const sim::Contact contact = sim::contactFromName(value());
      edits.push_back([contact](sim::SimConfig& c) { c.contact = contact; });
    }
    else
      usageError("sim: unknown option '" + a + "'");
  }
  // What each mode ignores would be a silent surprise: refused instead.
  if (int(!out.empty()) + int(!preview.empty()) + int(!bagOut.empty()) > 1)
    usageError("sim: --out writes a dataset, --bag a ROS bag and --preview a picture of the scene; "
               "give one");
  if (benchmark && !bagOut.empty())
    usageError("sim --benchmark writes an ARMI dataset (--out DIR); a bag holds one scene");
  if (benchmark && (presetGiven || seedGiven || !edits.empty()))
    usageError(
        "sim --benchmark: the benchmark is the paper preset over its own seeds "
        "(docs/benchmark.md); --preset, --seed and the scene options do not apply");
  if (previewFramesGiven && preview.empty())
    usageError("sim: --preview-frames needs --preview FILE");
  if (benchmark) preset = "paper";
  sim::SimConfig config = sim::SimConfig::preset(preset);
  for (auto& e : edits) e(config);

  if (benchmark) {
    if (out.empty()) usageError("sim --benchmark needs --out DIR");
    const auto seeds = sim::benchmarkSeeds();
    sim::writeDataset(config, seeds, true, out, [](std::int64_t d, std::int64_t t) {
      if (d % 300 == 0 || d == t) std::cerr << "\rwriting frame " << d << "/" << t << std::flush;
    });
    std::cerr << "\n";
    std::cout << out << ": the ARMI benchmark, " << seeds.size() << " scenes (paper preset)\n";
    return 0;
  }
  if (!out.empty()) {
    sim::writeDataset(config, {seed}, false, out, [](std::int64_t d, std::int64_t t) {
      if (d % 100 == 0 || d == t) std::cerr << "\rwriting frame " << d << "/" << t << std::flush;
    });
    std::cerr << "\n";
    std::cout << out << ": 1 scene, preset " << preset << ", seed " << seed << "\n";
    return 0;
  }
  sim::SceneSimulator s(config, seed);
  if (!bagOut.empty()) {
    writeBag(s, bagOut, {}, kMaxFrames);
    return 0;
  }
  if (!preview.empty()) {
    std::vector<cv::Mat> rows;
    std::size_t want = 0;
    while (auto f = s.next()) {
      if (want < previewFrames.size() && f->index == previewFrames[want]) {
        cv::Mat c = colorImage(*f), d = depthImage(*f), row;
        drawTruth(c, *f);
        drawTruth(d, *f);
        cv::hconcat(c, d, row);
        rows.push_back(row);
        if (++want == previewFrames.size()) break;
      }
    }
    if (rows.empty())
      usageError("sim: no preview frame inside the scene's " + std::to_string(s.frameCount()) +
                 " frames");
    cv::Mat grid;
    cv::vconcat(rows, grid);
    cv::resize(grid, grid, {}, 0.5, 0.5, cv::INTER_AREA);
    writePicture(preview, grid);
    std::cout << preview << ": " << rows.size() << " frames, color | depth, ground-truth boxes\n";
    return 0;
  }
  // Stream the scene and time it.
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t n = 0, people = 0;
  while (auto f = s.next()) ++n, people += std::int64_t(f->truth->size());
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t instances = 0;
  for (const auto& p : s.segments().people) instances += p.segments.size();
  std::cout << s.name() << " (preset " << preset << "): " << n << " frames 640x480 streamed in "
            << sec << " s = " << double(n) / sec << " frames/s; " << s.segments().people.size()
            << " players, " << instances << " activity instances, " << double(people) / double(n)
            << " people in view per frame\n";
  return 0;
}

}  // namespace adhuc::cli
