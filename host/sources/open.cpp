// Naming inputs: include/adhuc/sources/open.hpp.
#include "adhuc/sources/open.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "adhuc/error.hpp"
#include "adhuc/sources/openni2.hpp"
#include "adhuc/sources/pcd_sequence.hpp"
#include "adhuc/sources/rosbag.hpp"
#include "adhuc/sources/simulator.hpp"

namespace adhuc {

namespace fs = std::filesystem;

namespace {

// One organized PCD file as a one-frame sequence.
class SingleCloudSource final : public FrameSource {
 public:
  explicit SingleCloudSource(fs::path file)
      : file_(std::move(file)), frame_(pcd::readOrganizedPcd(file_).frame) {}
  std::string name() const override { return file_.string(); }
  const CameraIntrinsics& camera() const override { return frame_.camera; }

 protected:
  std::optional<RgbdFrame> read() override {
    if (done_) return std::nullopt;
    done_ = true;
    return frame_;
  }

 private:
  fs::path file_;
  RgbdFrame frame_;
  bool done_ = false;
};

std::uint64_t seedNumber(const std::string& spec, const std::string& s) {
  try {
    std::size_t used = 0;
    const unsigned long long v = std::stoull(s, &used);
    if (used == s.size() && !s.empty() && s[0] != '-') return v;
  } catch (const std::exception&) {
  }
  throw InvalidArgument("source '" + spec + "': expected a seed number, got '" + s + "'");
}

std::string notAFileOrFolder(const fs::file_status& st) {
  switch (st.type()) {
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "neither a file nor a folder";
  }
}

// SequenceOpener::identity of files: every regular file at or under `path`
// (a file, or a folder walked in name order; links followed, a dangling one
// skipped), by its name relative to `path`, its size and its modification
// time, digested (FNV-1a 64). The identity leaves out where the folder is;
// a feature cache finds a sequence by its absolute path
// (recognition/feature_cache.hpp). Empty if the file or folder itself cannot
// be read (opening the input then says why).
std::string filesIdentity(const fs::path& path) {
  std::vector<fs::path> files;
  std::error_code ec;
  const bool folder = fs::is_directory(path, ec);
  if (folder) {
    for (fs::recursive_directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code entry;
      if (it->is_regular_file(entry)) files.push_back(it->path());
    }
  } else {
    files.push_back(path);
  }
  if (ec) return {};
  std::sort(files.begin(), files.end());
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::string& v) {
    for (const unsigned char c : v) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;
  };
  for (const auto& f : files) {
    const auto size = fs::file_size(f, ec);
    if (ec) return {};
    const auto time = fs::last_write_time(f, ec).time_since_epoch().count();
    if (ec) return {};
    mix(folder ? fs::relative(f, path).generic_string() : f.filename().string());
    mix(std::to_string(size));
    mix(std::to_string(time));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return "files " + std::to_string(files.size()) + " " + hex;
}

std::string simIdentity(const std::string& preset, std::uint64_t seed) {
  return "simulator preset " + preset + " seed " + std::to_string(seed);
}

// Any source read without its color (depth-only:SPEC): what a depth camera
// would give; the labels and pixel labels of the source pass through.
class DepthOnlySource final : public FrameSource {
 public:
  explicit DepthOnlySource(std::unique_ptr<FrameSource> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return "depth-only:" + inner_->name(); }
  const CameraIntrinsics& camera() const override { return inner_->camera(); }
  const armi::SequenceLabels* activityLabels() const override { return inner_->activityLabels(); }
  const Image<std::int8_t>* pixelObjectLabels() const override {
    return inner_->pixelObjectLabels();
  }

 protected:
  std::optional<RgbdFrame> read() override {
    std::optional<RgbdFrame> f = inner_->next();
    if (f) f->color = Image<Rgb8>();
    return f;
  }

 private:
  std::unique_ptr<FrameSource> inner_;
};

bool keep(std::optional<armi::Split> split, std::optional<armi::Split> only) {
  return !only || !split || *split == *only;
}

}  // namespace

std::vector<SequenceOpener> openSequences(const std::string& spec,
                                          std::optional<armi::Split> only) {
  std::vector<SequenceOpener> out;
  if (spec.starts_with("depth-only:")) {
    out = openSequences(spec.substr(11), only);
    for (auto& s : out) {
      s.name = "depth-only:" + s.name;
      if (!s.identity.empty()) s.identity = "depth only, " + s.identity;
      s.open = [inner = std::move(s.open)]() {
        return std::unique_ptr<FrameSource>(new DepthOnlySource(inner()));
      };
    }
    return out;
  }
  if (spec.starts_with("sim:")) {
    const std::string rest = spec.substr(4);
    if (rest == "benchmark" || rest == "benchmark-large") {
      const auto seeds = rest == "benchmark" ? sim::benchmarkSeeds() : sim::largeBenchmarkSeeds();
      const sim::SimConfig config = sim::SimConfig::preset("paper");
      for (std::size_t i = 0; i < seeds.size(); ++i) {
        const auto split = i % 2 == 0 ? armi::Split::Train : armi::Split::Test;
        if (!keep(split, only)) continue;
        const std::uint64_t seed = seeds[i];
        out.push_back({"sim:paper:" + std::to_string(seed), split, std::nullopt,
                       [config, seed]() {
                         return std::unique_ptr<FrameSource>(new sim::SceneSimulator(config, seed));
                       },
                       simIdentity("paper", seed), /*group=*/""});
      }
      return out;
    }
    const std::size_t colon = rest.find(':');
    const std::string preset = rest.substr(0, colon);
    const auto names = sim::SimConfig::presetNames();
    if (std::find(names.begin(), names.end(), preset) == names.end())
      throw InvalidArgument("source '" + spec + "': unknown preset '" + preset +
                            "' (easy, paper, hard, contact, benchmark or benchmark-large)");
    std::uint64_t first = 1, last = 1;
    if (colon != std::string::npos) {
      const std::string seeds = rest.substr(colon + 1);
      const std::size_t dash = seeds.find('-');
      first = seedNumber(spec, seeds.substr(0, dash));
      last = dash == std::string::npos ? first : seedNumber(spec, seeds.substr(dash + 1));
      if (last < first || last - first >= 10000)
        throw InvalidArgument("source '" + spec +
                              "': seed range must be FIRST-LAST, at most 10000");
    }
    const sim::SimConfig config = sim::SimConfig::preset(preset);
    if (!keep(std::nullopt, only)) return out;
    for (std::uint64_t seed = first; seed <= last; ++seed)
      out.push_back({"sim:" + preset + ":" + std::to_string(seed), std::nullopt, std::nullopt,
                     [config, seed]() {
                       return std::unique_ptr<FrameSource>(new sim::SceneSimulator(config, seed));
                     },
                     simIdentity(preset, seed), /*group=*/""});
    return out;
  }
  if (spec.starts_with("bag:")) {
    const bag::BagSpec b = bag::BagSpec::parse(spec.substr(4));
    out.push_back({spec, std::nullopt, std::nullopt,
                   [b]() { return std::unique_ptr<FrameSource>(new bag::BagSource(b)); },
                   [&] {
                     const std::string files = filesIdentity(b.file);
                     return files.empty() ? files : "bag " + spec.substr(4) + " " + files;
                   }(),
                   /*group=*/""});
    return out;
  }
  if (spec == "openni2" || spec.starts_with("openni2:")) {
    const std::string uri = spec == "openni2" ? "device" : "device:" + spec.substr(8);
    out.push_back({spec, std::nullopt, std::nullopt,
                   [uri]() {
                     return std::unique_ptr<FrameSource>(new openni2::OpenNi2Source(uri));
                   },
                   /*identity=*/"", /*group=*/""});
    return out;
  }
  const fs::path p(spec);
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InvalidArgument("source '" + spec + "': no such file or folder");
  const fs::file_status st = fs::status(p, ec);
  if (!fs::is_regular_file(st) && !fs::is_directory(st))
    throw InvalidArgument("source '" + spec + "': " + notAFileOrFolder(st) +
                          "; a source is a file (.pcd, .oni) or a folder");
  if (fs::is_regular_file(st)) {
    const std::string ext = p.extension().string();
    if (ext == ".pcd") {
      out.push_back({spec, std::nullopt, 1,
                     [p]() { return std::unique_ptr<FrameSource>(new SingleCloudSource(p)); },
                     filesIdentity(p), /*group=*/""});
    } else if (ext == ".oni") {
      // Read by the engine (checked, then decoded frame by frame), not by
      // OpenNI2's player: no real-time pacing, no seeks (docs/formats.md).
      out.push_back({spec, std::nullopt, std::nullopt,
                     [p]() {
                       return std::unique_ptr<FrameSource>(new openni2::OniFileSource(p));
                     },
                     filesIdentity(p), /*group=*/""});
    } else {
      throw InvalidArgument("source '" + spec + "': not a .pcd or .oni file");
    }
    return out;
  }
  if (fs::exists(p / "dataset.json")) {
    const armi::DatasetIndex index = armi::readIndex(p);
    const std::string datasetIdentity = filesIdentity(p / "dataset.json");
    for (const auto& s : index.sequences) {
      if (!keep(s.split, only)) continue;
      const fs::path dir = p / s.id;
      const auto activities = index.activities;
      out.push_back({dir.string(), s.split, std::nullopt,
                     [dir, activities]() {
                       return std::unique_ptr<FrameSource>(
                           new armi::SequenceSource(dir, activities));
                     },
                     [&] {
                       const std::string files = filesIdentity(dir);
                       return files.empty() || datasetIdentity.empty()
                                  ? std::string()
                                  : "dataset.json " + datasetIdentity + ", sequence " + files;
                     }(),
                     s.subject});
    }
    return out;
  }
  bool pcds = false, grabber = false;
  fs::directory_iterator listing(p, ec);
  if (ec) throw DataError("source '" + spec + "': cannot list the folder: " + ec.message());
  for (const auto& e : listing) {
    const std::string n = e.path().filename().string();
    pcds = pcds || e.path().extension() == ".pcd";
    grabber = grabber || (n.starts_with("frame_") && n.find("_depth.") != std::string::npos);
  }
  if (grabber) {
    out.push_back({spec, std::nullopt, std::nullopt,
                   [p]() {
                     return std::unique_ptr<FrameSource>(new pcd::GrabberSequenceSource(p));
                   },
                   filesIdentity(p), /*group=*/""});
  } else if (pcds) {
    out.push_back({spec, std::nullopt, std::nullopt,
                   [p]() { return std::unique_ptr<FrameSource>(new pcd::PcdSequenceSource(p)); },
                   filesIdentity(p), /*group=*/""});
  } else {
    throw InvalidArgument("source '" + spec +
                          "': a folder with no dataset.json, *.pcd or frame_*_depth.* files");
  }
  return out;
}

bool isLiveSource(const std::string& spec) {
  return spec == "openni2" || spec.starts_with("openni2:");
}

}  // namespace adhuc
