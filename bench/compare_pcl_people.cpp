// The AdHuC localizer against PCL's GroundBasedPeopleDetectionApp (Munaro et
// al.) on the same frames: detection precision and recall (the matching rule
// of docs/localization.md: 3D centres within 0.5 m, persons at least half
// visible) and the time per frame, both on one core, measured in this run.
//
//   build/bin/adhuc_compare_pcl_people PCL_SVM.yaml [--sequences N] [--frames N]
//
// Inputs: the simulated benchmark's test scenes (every 3rd frame, after the
// first 30), and, where ../shared/data has them, five_people.pcd (5 people)
// and the grabber frames (none). PCL's app is given the ground plane our
// RANSAC finds in the same frame (its tutorial asks a user to click three
// floor points instead) and its tutorial's settings: voxel 0.06 m, person
// heights 1.3-2.3 m, minimum confidence -1.5, PCL's trained HOG SVM.
#include <pcl/people/ground_based_people_detection_app.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "adhuc/adhuc.hpp"

namespace {

using adhuc::RgbdFrame;
using PointT = pcl::PointXYZRGBA;

struct Score {
  long truths = 0, reports = 0, tp = 0, frames = 0;
  double ms = 0;
  void add(const std::vector<adhuc::PersonTruth>* truth,
           const std::vector<std::array<float, 3>>& centres, double frameMs, bool countAll) {
    ++frames;
    ms += frameMs;
    std::vector<char> used(centres.size(), 0);
    long matchedDontCare = 0;
    if (truth)
      for (const auto& t : *truth) {
        const bool evaluated = t.visible.value_or(1.0) >= 0.5;
        truths += evaluated;
        for (std::size_t k = 0; k < centres.size(); ++k) {
          if (used[k]) continue;
          const double dx = centres[k][0] - t.center[0], dy = centres[k][1] - t.center[1],
                       dz = centres[k][2] - t.center[2];
          if (dx * dx + dy * dy + dz * dz > 0.25) continue;
          used[k] = 1;
          if (evaluated)
            ++tp;
          else
            ++matchedDontCare;
          break;
        }
      }
    reports += long(centres.size()) - (countAll ? 0 : matchedDontCare);
  }
};

pcl::PointCloud<PointT>::Ptr toCloud(const RgbdFrame& f) {
  pcl::PointCloud<PointT>::Ptr c(new pcl::PointCloud<PointT>);
  c->width = std::uint32_t(f.depthM.width());
  c->height = std::uint32_t(f.depthM.height());
  c->is_dense = false;
  c->points.resize(std::size_t(c->width) * c->height);
  const auto& k = f.camera;
  for (int y = 0; y < f.depthM.height(); ++y)
    for (int x = 0; x < f.depthM.width(); ++x) {
      PointT& p = c->points[std::size_t(y) * c->width + std::size_t(x)];
      const float z = f.depthM.at(x, y);
      if (z > 0 && std::isfinite(z)) {
        p.x = float((x - k.cx) * z / k.fx), p.y = float((y - k.cy) * z / k.fy), p.z = z;
      } else {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      }
      if (f.hasColor()) {
        const auto& rgb = f.color.at(x, y);
        p.r = rgb.r, p.g = rgb.g, p.b = rgb.b, p.a = 255;
      }
    }
  return c;
}

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: adhuc_compare_pcl_people PCL_SVM.yaml [--sequences N] [--frames N]\n";
    return 64;
  }
  const std::string yaml = argv[1];
  std::size_t sequences = 4;
  long frames = 300;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--sequences") sequences = std::stoul(argv[i + 1]);
    if (std::string(argv[i]) == "--frames") frames = std::stol(argv[i + 1]);
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::people::PersonClassifier<pcl::RGB> classifier;
  if (!classifier.loadSVMFromFile(yaml)) {
    std::cerr << yaml << ": PCL could not read the SVM\n";
    return 1;
  }
  struct Input {
    std::string name;
    std::vector<adhuc::SequenceOpener> seqs;
    int every, skip;
  };
  std::vector<Input> inputs;
  auto seqs = adhuc::openSequences("sim:benchmark", adhuc::armi::Split::Test);
  if (seqs.size() > sequences) seqs.resize(sequences);
  inputs.push_back({"simulated benchmark, test scenes", seqs, 3, 30});
  const std::filesystem::path data = std::filesystem::path(ADHUC_SHARED_DATA_DIR) / "pcl";
  if (std::filesystem::exists(data / "five_people.pcd"))
    inputs.push_back(
        {"five_people.pcd", adhuc::openSequences((data / "five_people.pcd").string()), 1, 0});
  if (std::filesystem::exists(data / "grabber_sequences/tiff"))
    inputs.push_back({"grabber_sequences/tiff",
                      adhuc::openSequences((data / "grabber_sequences/tiff").string()), 1, 0});

  std::printf("| input | method | frames | precision | recall | reports | ms per frame |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& in : inputs) {
    Score ours, pclScore;
    for (const auto& s : in.seqs) {
      auto src = s.open();
      adhuc::localization::Localizer loc;
      for (long n = 0; n < frames + in.skip; ++n) {
        auto f = src->next();
        if (!f) break;
        // Ours runs on every frame (it follows the planes); scored where PCL runs.
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = loc.localize(*f);
        const double oursMs = msSince(t0);
        if (n < in.skip || n % in.every) continue;
        std::vector<std::array<float, 3>> mine;
        for (const auto& c : r.people) mine.push_back(c.centroid);
        const auto* truth = f->truth ? &*f->truth : nullptr;
        ours.add(truth, mine, oursMs, false);

        std::vector<std::array<float, 3>> theirs;
        double pclMs = 0;
        if (r.ground && f->hasColor()) {
          auto cloud = toCloud(*f);
          const auto t1 = std::chrono::steady_clock::now();
          pcl::people::GroundBasedPeopleDetectionApp<PointT> app;
          Eigen::VectorXf ground(4);
          ground << r.ground->normal[0], r.ground->normal[1], r.ground->normal[2], r.ground->d;
          Eigen::Matrix3f K;
          K << float(f->camera.fx), 0, float(f->camera.cx), 0, float(f->camera.fy),
              float(f->camera.cy), 0, 0, 1;
          app.setVoxelSize(0.06f);
          app.setIntrinsics(K);
          app.setClassifier(classifier);
          app.setPersonClusterLimits(1.3f, 2.3f, 0.1f, 8.0f);
          app.setInputCloud(cloud);
          app.setGround(ground);
          std::vector<pcl::people::PersonCluster<PointT>> clusters;
          app.compute(clusters);
          for (auto& c : clusters)
            if (c.getPersonConfidence() > -1.5f) {
              const Eigen::Vector3f t = c.getTCenter();
              theirs.push_back({t[0], t[1], t[2]});
            }
          pclMs = msSince(t1);
        }
        pclScore.add(truth, theirs, pclMs, false);
      }
    }
    auto row = [&](const char* method, const Score& s) {
      const bool hasTruth = s.truths > 0;
      char precision[32] = "-", recall[32] = "-";
      if (hasTruth) {
        std::snprintf(precision, sizeof precision, "%.3f",
                      s.reports ? double(s.tp) / double(s.reports) : 1.0);
        std::snprintf(recall, sizeof recall, "%.3f", double(s.tp) / double(s.truths));
      }
      std::printf("| %s | %s | %ld | %s | %s | %ld | %.2f |\n", in.name.c_str(), method, s.frames,
                  precision, recall, s.reports, s.frames ? s.ms / double(s.frames) : 0.0);
    };
    row("AdHuC localizer", ours);
    row("PCL GroundBasedPeopleDetectionApp", pclScore);
    std::fflush(stdout);
  }
  return 0;
}
