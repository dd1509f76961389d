// adhuc features: the human-centred features of every person (METHOD.md
// sec. 3-4) written as text or binary (docs/formats.md), drawn like the
// paper's Fig. 5(h), and summarized: how many, where they fall, how long.
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "adhuc/adhuc.hpp"
#include "adhuc/features/feature_extractor.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

namespace adhuc::cli {

namespace fs = std::filesystem;
using features::Feature;

namespace {

// Where features fall, by what the pixel shows (simulated sources) and
// whether it lies inside a ground-truth person box.
struct Placement {
  std::int64_t total = 0, insideTruthBox = 0, withTruth = 0;
  std::map<std::string, std::int64_t> onObject;

  void add(const Feature& f, const std::vector<PersonTruth>* truth,
           const Image<std::int8_t>* objects) {
    ++total;
    if (truth) {
      ++withTruth;
      for (const auto& p : *truth)
        if (f.x >= p.box.x && f.y >= p.box.y && f.x < p.box.x + p.box.width &&
            f.y < p.box.y + p.box.height) {
          ++insideTruthBox;
          break;
        }
    }
    if (objects && f.x < objects->width() && f.y < objects->height())
      ++onObject[sim::objectLabelName(objects->at(f.x, f.y))];
  }
  nlohmann::json json() const {
    nlohmann::json j{{"features", total}};
    if (withTruth)
      j["inside_truth_box"] = double(insideTruthBox) / double(std::max<std::int64_t>(withTruth, 1));
    if (!onObject.empty()) j["on_object"] = onObject;
    return j;
  }
};

// Fig. 5(h): each feature a circle of its support's size, in its person's color.
void drawFeatures(const RgbdFrame& f, const std::vector<Feature>& feats,
                  const std::vector<AffiliationRegion>& regions, const fs::path& file) {
  cv::Mat img = frameImage(f);
  for (const auto& r : regions)
    cv::rectangle(img, cv::Rect(r.box.x, r.box.y, r.box.width, r.box.height), idColor(r.id), 1);
  for (const auto& ft : feats) {
    const cv::Scalar c = ft.person < 0 ? cv::Scalar(0, 0, 255) : idColor(ft.person);
    const int radius = std::max(2, ft.region.side / 2);
    cv::circle(img, cv::Point(ft.x, ft.y), radius, c, 1, cv::LINE_AA);
    cv::circle(img, cv::Point(ft.x, ft.y), 1, c, cv::FILLED);
  }
  cv::putText(
      img, "frame " + std::to_string(f.index) + ", " + std::to_string(feats.size()) + " features",
      cv::Point(6, img.rows - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1);
  if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write the picture");
}

// docs/formats.md, "features, text": one line per feature.
void writeText(std::ostream& out, const std::string& sequence, const Feature& f) {
  out << sequence << ' ' << f.frame << ' ' << f.person << ' ' << f.x << ' ' << f.y << ' '
      << std::setprecision(6) << f.zM << ' ' << f.response << ' ' << f.supportDepthM << ' '
      << f.region.side << ' ' << f.support.deltaM << ' ' << f.region.frames;
  for (const float v : f.descriptor) out << ' ' << v;
  out << '\n';
}

// docs/formats.md, "features, binary": little-endian records.
void writeBinary(std::ostream& out, std::uint32_t sequence, const Feature& f) {
  auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  put(sequence);
  put(std::int64_t(f.frame));
  put(std::int32_t(f.person));
  put(std::int32_t(f.x));
  put(std::int32_t(f.y));
  put(float(f.zM));
  put(std::int64_t(f.response));
  put(float(f.supportDepthM));
  put(std::int32_t(f.region.side));
  put(float(f.support.deltaM));
  put(std::int32_t(f.region.frames));
  put(std::uint32_t(f.descriptor.size()));
  out.write(reinterpret_cast<const char*>(f.descriptor.data()),
            std::streamsize(f.descriptor.size() * sizeof(float)));
}

}  // namespace

int cmdFeatures(const std::vector<std::string>& args, const DeviceSelection& device) {
  for (const auto& a : args)
    if (a == "--representation" || a == "--shard") return cmdFeatureCache(args, device);
  PipelineOptions o;
  std::string source, out, draw, jsonOut, format = "text";
  bool describe = true, compare = false;
  features::DetectionParameters detection;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "features")) continue;
    const std::string& a = args[i];
    if ((a == "--out" || a == "-o" || a == "--draw" || a == "--json" || a == "--format") &&
        i + 1 < args.size()) {
      const std::string& v = args[++i];
      (a == "--draw" ? draw : a == "--json" ? jsonOut : a == "--format" ? format : out) = v;
    } else if ((a == "--threshold" || a == "--alpha") && i + 1 < args.size()) {
      (a == "--alpha" ? detection.alpha : detection.threshold) =
          parseReal("features: " + a, args[i + 1]);
      ++i;
    } else if (a == "--no-descriptors") {
      describe = false;
    } else if (a == "--compare-whole-frame") {
      compare = true;
    } else if (!a.starts_with("-") && source.empty()) {
      source = a;
    } else {
      usageError("features: unknown option '" + a + "'");
    }
  }
  if (source.empty()) usageError("features: needs a source");
  if (format != "text" && format != "binary") usageError("features: --format needs text or binary");
  if (format == "binary" && out.empty()) usageError("features: --format binary needs --out FILE");
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("features: '" + source + "' holds no sequence");
  if (!draw.empty()) fs::create_directories(draw);
  PipelineParameters pp = pipelineParameters(o, /*localization=*/true);
  pp.representation = features::Representation::AdHuC;
  pp.features.describe = describe;
  pp.features.detection = detection;
  auto backend = makeBackend(device);
  std::cerr << "features: " << backend->description() << "\n";

  std::ostringstream text;
  std::ostringstream binary;
  if (format == "text")
    text << "# adhuc-features/1: sequence frame person x y z_m response support_depth_m "
            "support_side_px support_delta_m support_frames descriptor["
         << description::kDescriptorLength << "]\n";
  else
    binary.write("ADHUCF01", 8);

  Placement ours, whole;
  std::int64_t frames = 0, personFrames = 0;
  double featureMs = 0, wholeMs = 0, pipelineMs = 0;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    features::WholeFrameCuboidDetector cuboid(detection);
    // What the delayed features need of their frame: truth, objects, picture.
    struct Past {
      RgbdFrame frame;
      std::vector<AffiliationRegion> regions;
      std::optional<Image<std::int8_t>> objects;
    };
    std::deque<Past> past;
    runSequence(
        sequences[s], o, pp, *backend, [](const RgbdFrame&, const FrameSource&) {},
        [&](const FrameRun& r, const FrameSource& src) {
          const Image<std::int8_t>* objects = src.pixelObjectLabels();
          const int latency = r.pipeline.latencyFrames();
          past.push_back({r.frame, r.result.regions,
                          objects ? std::optional(*objects) : std::nullopt});
          while (past.size() > std::size_t(latency + 1)) past.pop_front();
          const auto& feats = r.result.features;
          const double ms = r.result.ms.featuresMs;
          const std::int64_t t = r.frame.index - latency;
          const Past* then = nullptr;
          for (const auto& p : past)
            if (p.frame.index == t) then = &p;
          if (then) {
            ++frames;
            featureMs += ms;
            pipelineMs += r.result.ms.totalMs();
            personFrames += std::int64_t(then->regions.size());
            const auto* truth = then->frame.truth ? &*then->frame.truth : nullptr;
            const auto* thenObjects = then->objects ? &*then->objects : nullptr;
            for (const auto& f : feats) {
              ours.add(f, truth, thenObjects);
              if (format == "text")
                writeText(text, sequences[s].name, f);
              else
                writeBinary(binary, std::uint32_t(s), f);
            }
            std::vector<Feature> wholeFeats;
            if (compare) {
              const auto t1 = std::chrono::steady_clock::now();
              wholeFeats = cuboid.process(*backend, r.frame);
              wholeMs += msSince(t1);
              for (const auto& f : wholeFeats) whole.add(f, truth, thenObjects);
            }
            if (!draw.empty()) {
              char name[64];
              std::snprintf(name, sizeof name, "s%03zu_%06lld.png", s, static_cast<long long>(t));
              drawFeatures(then->frame, feats, then->regions, fs::path(draw) / name);
              if (compare) {
                std::snprintf(name, sizeof name, "s%03zu_%06lld_whole_frame.png", s,
                              static_cast<long long>(t));
                drawFeatures(then->frame, wholeFeats, {}, fs::path(draw) / name);
              }
            }
          } else if (compare) {
            cuboid.process(*backend, r.frame);  // keep its history in step
          }
        });
  }
  const std::string payload = format == "text" ? text.str() : binary.str();
  if (out.empty())
    std::cout << payload;
  else
    writeFileAtomically(out, payload);

  nlohmann::json summary{
      {"source", source},
      {"device", backend->description()},
      {"frames", frames},
      {"person_frames", personFrames},
      {"features_per_person_frame", personFrames ? double(ours.total) / double(personFrames) : 0.0},
      {"ms_per_frame_features", frames ? featureMs / double(frames) : 0.0},
      {"ms_per_frame_pipeline", frames ? pipelineMs / double(frames) : 0.0},
      {"human_centred", ours.json()}};
  if (compare) {
    summary["whole_frame_cuboid"] = whole.json();
    summary["whole_frame_cuboid"]["ms_per_frame"] = frames ? wholeMs / double(frames) : 0.0;
  }
  std::cerr << "features: " << frames << " frames, " << ours.total << " features (" << std::fixed
            << std::setprecision(2)
            << (personFrames ? double(ours.total) / double(personFrames) : 0.0)
            << " per person per frame), " << (frames ? featureMs / double(frames) : 0.0)
            << " ms per frame for detection + description\n";
  if (ours.withTruth)
    std::cerr << "features: " << std::setprecision(1)
              << 100.0 * double(ours.insideTruthBox) / double(ours.withTruth)
              << "% inside a ground-truth person box\n";
  if (compare && whole.withTruth)
    std::cerr << "features: whole-frame cuboid detector: " << whole.total << " features, "
              << 100.0 * double(whole.insideTruthBox) / double(whole.withTruth)
              << "% inside a ground-truth person box\n";
  if (!jsonOut.empty()) writeFileAtomically(jsonOut, summary.dump(1) + "\n");
  return 0;
}

}  // namespace adhuc::cli
