// The feature cache: include/adhuc/recognition/feature_cache.hpp; its files
// are described in docs/formats.md ("feature cache").
#include "adhuc/recognition/feature_cache.hpp"

#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "adhuc/error.hpp"
#include "adhuc/files.hpp"
#include "adhuc/kernel_abi.h"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/version.hpp"
#include "localization/fnv1a.hpp"
#include "recognition/parameters_json.hpp"
#include "sources/files.hpp"

namespace adhuc::detail {
const char* engineSourceDigest();  // generated: cmake/engine_fingerprint_script.cmake
}

namespace adhuc::recognition {

namespace fs = std::filesystem;
using nlohmann::json;

static_assert(std::endian::native == std::endian::little,
              "the cache's files are little-endian, written as the memory holds them");

namespace {

constexpr const char* kManifestFormat = "adhuc-feature-cache/1";
constexpr char kFileMagic[8] = {'A', 'D', 'H', 'U', 'C', 'F', 'C', '1'};

std::string hex16(std::uint64_t v) {
  char s[17];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(v));
  return s;
}

std::uint64_t digest(std::string_view bytes) {
  localization::detail::Fnv1a h;
  h.bytes(bytes);
  return h.h;
}

json localizerJson(const localization::Localizer::Parameters& p) {
  const auto& pl = p.planes;
  const auto& d = p.depthOfInterest;
  return {
      {"grid_step", p.gridStep},
      {"neighbour_jump_m", p.neighbourJumpM},
      {"min_points", p.minPoints},
      {"min_height_m", p.minHeightM},
      {"max_height_m", p.maxHeightM},
      {"max_size_m2", p.maxSizeM2},
      {"planarity_ratio", p.planarityRatio},
      {"max_person_width_m", p.maxPersonWidthM},
      {"head_prominence_m", p.headProminenceM},
      {"merge_distance_m", p.mergeDistanceM},
      {"body_depth_m", p.bodyDepthM},
      {"body_motion_m", p.bodyMotionM},
      {"sudden_growth_factor", p.suddenGrowthFactor},
      {"last_person_merge_m", p.lastPersonMergeM},
      {"contact_slices", p.contactSlices},
      {"contact_slice_max_depth_m", p.contactSliceMaxDepthM},
      {"fragment_share", p.fragmentShare},
      {"fragment_margin_m", p.fragmentMarginM},
      {"hog", p.useHog ? (p.hog ? p.hog : localization::HogModel::simDefault())->fingerprint()
                       : std::string("none")},
      {"depth_hog",
       p.useDepthHog
           ? (p.depthHog ? p.depthHog : localization::HogModel::simDepthDefault())->fingerprint()
           : std::string("none")},
      {"planes",
       {{"inlier_distance_m", pl.inlierDistanceM},
        {"max_tilt_deg", pl.maxTiltDeg},
        {"track_distance_m", pl.trackDistanceM},
        {"iterations", pl.iterations},
        {"min_inliers", pl.minInliers},
        {"rescan_frames", pl.rescanFrames}}},
      {"depth_of_interest",
       {{"width_m", d.widthM},
        {"bandwidth_m", d.bandwidthM},
        {"bin_m", d.binM},
        {"min_depth_m", d.minDepthM},
        {"max_depth_m", d.maxDepthM},
        {"min_points", d.minPoints}}}};
}

json baselineJson(const localization::BaselineLocalizer::Parameters& p) {
  return {{"windows", p.windows},
          {"first_scale", p.firstScale},
          {"scale_step", p.scaleStep},
          {"group_overlap", p.groupOverlap},
          {"depth_band_m", p.depthBandM},
          {"grid_step", p.gridStep},
          {"model", (p.model ? p.model : localization::simWindowModel())->fingerprint()}};
}

json trackerJson(const tracking::Tracker::Parameters& p, std::optional<float> birthHogMargin) {
  return {{"loose_distance_m", p.looseDistanceM},
          {"appearance_weight", p.appearanceWeight},
          {"confirm_frames", p.confirmFrames},
          {"hidden_birth_depth_m", p.hiddenBirthDepthM},
          {"birth_hog_margin", p.birthHogMargin},
          {"birth_hog_margin_set", birthHogMargin ? json(*birthHogMargin) : json(nullptr)},
          {"max_lost_frames", p.maxLostFrames},
          {"reid_speed_mps", p.reidSpeedMps},
          {"reid_max_distance_m", p.reidMaxDistanceM},
          {"reid_min_confidence", p.reidMinConfidence},
          {"velocity_damping", p.velocityDamping},
          {"appearance",
           {{"selectors", p.appearance.selectors},
            {"measurement_noise", p.appearance.measurementNoise},
            {"process_noise", p.appearance.processNoise}}}};
}

// The model file's feature parameters and what only a collection needs:
// whether features were described, and Harris3D's channel.
json featuresJson(const features::HumanCenteredFeatures::Parameters& p) {
  json j = detail::featureParametersJson(p);
  j["describe"] = p.describe;
  j["harris3d"]["depth"] = p.harris3d.depth;
  return j;
}

// The first key path where two parameter documents differ, with both values.
std::string firstDifference(const json& a, const json& b, const std::string& at = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string path = at.empty() ? k : at + "." + k;
      if (!b.contains(k)) return path + " (only in one)";
      const std::string d = firstDifference(v, b[k], path);
      if (!d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return (at.empty() ? k : at + "." + k) + " (only in one)";
    return "";
  }
  return a == b ? "" : at + " (" + a.dump() + " against " + b.dump() + ")";
}

// ---- the per-sequence file ------------------------------------------------------

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s) {
    put(std::uint32_t(s.size()));
    bytes_ += s;
  }
  template <class T>
  void array(const T* data, std::size_t n) {
    bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(std::string_view bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}
  template <class T>
  T get(const char* field) {
    T v;
    std::memcpy(&v, take(sizeof v, field), sizeof v);
    return v;
  }
  std::string text(const char* field, std::size_t most) {
    const auto n = get<std::uint32_t>(field);
    if (n > most) fail(field, "a length of " + std::to_string(n) + " bytes");
    if (n == 0) return {};
    return std::string(take(n, field), n);
  }
  template <class T>
  void array(T* out, std::size_t n, const char* field) {
    if (n == 0) return;  // `out` may be an empty vector's null data()
    if (n > (bytes_.size() - at_) / sizeof(T)) fail(field, "the file ends early");
    std::memcpy(out, take(n * sizeof(T), field), n * sizeof(T));
  }
  bool done() const { return at_ == bytes_.size(); }
  std::size_t remaining() const { return bytes_.size() - at_; }
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw DataError(file_ + ": feature cache file, " + field + ": " + what + " (at byte " +
                    std::to_string(at_) + "); remove it to extract that sequence again");
  }

 private:
  const char* take(std::size_t n, const char* field) {
    if (n > bytes_.size() - at_) fail(field, "the file ends early");
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
  std::string file_;
};

void writeInstance(Writer& w, const Instance& in) {
  const int rows = in.descriptors.rows();
  if (in.channels.size() != std::size_t(rows) || in.places.size() != std::size_t(rows))
    throw InvalidArgument("feature cache: an instance of " + in.sequence +
                          " has descriptors, channels and places of different counts");
  w.put(std::int32_t(in.person));
  w.text(in.activity);
  w.put(std::int64_t(in.start));
  w.put(std::int64_t(in.end));
  w.put(std::int32_t(in.track));
  w.put(std::uint32_t(rows));
  w.array(in.descriptors.values().data(), in.descriptors.values().size());
  for (const int c : in.channels) w.put(std::int32_t(c));
  for (const auto& p : in.places) {
    w.put(std::int64_t(p.frame));
    w.put(std::int32_t(p.x));
    w.put(std::int32_t(p.y));
  }
}

// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or code
// points past U+10FFFF): activity names go into JSON outputs.
bool isUtf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (n < 0) return false;
    if (n > 0 && i + std::size_t(n) >= s.size()) return false;  // cut short
    std::uint32_t cp = n == 0 ? c : c & (0x3fu >> n);
    for (int k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + std::size_t(k)]);
      if ((d >> 6) != 2) return false;
      cp = (cp << 6) | (d & 0x3fu);
    }
    static constexpr std::uint32_t least[] = {0, 0x80, 0x800, 0x10000};
    if (cp < least[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += std::size_t(n) + 1;
  }
  return true;
}

Instance readInstance(Reader& r, const SequenceOpener& s, int channels) {
  Instance in;
  in.sequence = s.name;
  in.split = s.split;
  in.person = r.get<std::int32_t>("instance person");
  in.activity = r.text("instance activity", 256);
  if (in.activity.empty() || !isUtf8(in.activity))
    r.fail("instance activity", "not a name (empty, or not UTF-8)");
  in.start = r.get<std::int64_t>("instance start");
  in.end = r.get<std::int64_t>("instance end");
  if (in.end < in.start) r.fail("instance end", "before its start");
  in.track = r.get<std::int32_t>("instance track");
  const auto rows = r.get<std::uint32_t>("instance descriptors");
  if (in.track < 0 && rows) r.fail("instance descriptors", "descriptors without a track");
  const std::size_t dims = std::size_t(description::kDescriptorLength);
  // Each row: its values, its channel and its place (frame, x, y).
  const std::size_t rowBytes = dims * sizeof(std::uint16_t) + 4 + 16;
  if (rows > r.remaining() / rowBytes)
    r.fail("instance descriptors", std::to_string(rows) + " rows: the file ends early");
  std::vector<std::uint16_t> all(std::size_t(rows) * dims);
  r.array(all.data(), all.size(), "instance descriptors");
  for (const auto v : all)
    if (v > ADHUC_MAX_WORD_VALUE)
      r.fail("instance descriptors", "a value of " + std::to_string(v) + " (at most " +
                                         std::to_string(ADHUC_MAX_WORD_VALUE) + ")");
  in.descriptors.reserve(rows);
  for (std::uint32_t k = 0; k < rows; ++k)
    in.descriptors.addQuantized(std::span<const std::uint16_t>(all.data() + k * dims, dims));
  in.channels.resize(rows);
  for (auto& c : in.channels) {
    c = r.get<std::int32_t>("instance channels");
    if (c < 0 || c >= channels)
      r.fail("instance channels", "channel " + std::to_string(c) + " of a representation with " +
                                      std::to_string(channels));
  }
  in.places.resize(rows);
  for (auto& p : in.places) {
    p.frame = r.get<std::int64_t>("instance places");
    p.x = r.get<std::int32_t>("instance places");
    p.y = r.get<std::int32_t>("instance places");
    if (p.frame < in.start || p.frame > in.end)
      r.fail("instance places", "a descriptor of frame " + std::to_string(p.frame) +
                                    " outside its segment");
  }
  return in;
}

std::string readWhole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(file.string() + ": cannot open the feature cache file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw DataError(file.string() + ": cannot read the feature cache file");
  return bytes;
}

json manifest(const CollectionKey& k) {
  return {{"format", kManifestFormat},
          {"representation", k.representation},
          {"max_frames", k.maxFrames},
          {"engine", k.engine},
          {"parameters", json::parse(k.parameters)}};
}

}  // namespace

std::string engineFingerprint() {
  return hex16(digest(std::string(kVersionString) + " " + adhuc::detail::engineSourceDigest()));
}

CollectionKey collectionKey(const PipelineParameters& p, std::int64_t maxFrames) {
  if (!p.localizer || !p.representation)
    throw InvalidArgument("feature cache: a collection needs its localizer and representation set");
  const json parameters{
      {"localizer", localization::localizerKindName(*p.localizer)},
      {"engine_localizer", localizerJson(p.engine)},
      {"baseline", baselineJson(p.baseline)},
      {"engine_on_depth_only", p.engineOnDepthOnly},
      {"tracker", trackerJson(p.tracker, p.birthHogMargin)},
      {"forget_unseen", p.forgetUnseen},
      {"window_frames", p.windowFrames},
      {"features", featuresJson(p.features)}};
  return {features::representationName(*p.representation), parameters.dump(), maxFrames,
          engineFingerprint()};
}

namespace {

// Creates `file` holding `text` unless it exists: written under a name no
// other process or node uses, then hard-linked into place, which fails if
// another got there first (shards of a job array start together).
void createOnce(const fs::path& file, const std::string& text) {
  std::error_code ec;
  if (fs::exists(file, ec)) return;
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  std::random_device random;
  const fs::path staged = file.string() + ".new-" + host + "-" + std::to_string(::getpid()) +
                          "-" + hex16((std::uint64_t(random()) << 32) ^ random());
  writeFileAtomically(staged, text);
  const int linked = ::link(staged.c_str(), file.c_str());
  const int why = errno;
  fs::remove(staged, ec);
  if (linked != 0 && why != EEXIST)
    throw Error(file.string() + ": cannot create the feature cache's cache.json: " +
                std::strerror(why));
}

// A string or integer field of cache.json, or what stands for "absent or of
// another type" in the messages.
std::string stringField(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string("(none)");
}

}  // namespace

FeatureCache::FeatureCache(fs::path dir, CollectionKey key)
    : dir_(std::move(dir)), key_(std::move(key)) {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
    throw InvalidArgument(dir_.string() + ": a feature cache is a folder; this is a file");
  fs::create_directories(dir_, ec);
  if (ec) throw Error(dir_.string() + ": cannot make the feature cache folder: " + ec.message());
  const fs::path file = dir_ / "cache.json";
  const json want = manifest(key_);
  keyDigest_ = hex16(digest(want.dump()));
  createOnce(file, want.dump(1) + "\n");
  const json have = files::parseJsonText(readWhole(file), file.string(), 16);
  const std::string where = file.string() + ": this folder caches ";
  const std::string what = "; name another folder for this one (--features, --out)";
  if (!have.is_object() || stringField(have, "format") != kManifestFormat)
    throw DataError(file.string() + ": not a feature cache's cache.json (format is not " +
                    kManifestFormat + ")");
  if (stringField(have, "representation") != key_.representation)
    throw DataError(where + "the " + stringField(have, "representation") +
                    " representation, not " + key_.representation + what);
  const auto frames = have.find("max_frames");
  if (frames == have.end() || !frames->is_number_integer() ||
      frames->get<std::int64_t>() != key_.maxFrames)
    throw DataError(where + "collections of " + (frames == have.end() ? "?" : frames->dump()) +
                    " frames a sequence (-1: all), not " + std::to_string(key_.maxFrames) + what);
  if (stringField(have, "engine") != key_.engine)
    throw DataError(where + "features of another build of the engine (" +
                    stringField(have, "engine") + ", this one is " + key_.engine + ")" + what);
  const auto parameters = have.find("parameters");
  const std::string d =
      firstDifference(parameters == have.end() ? json() : *parameters, want["parameters"]);
  if (!d.empty()) throw DataError(where + "features made with other parameters: " + d + what);
}

namespace {

// The name a sequence is cached under: a file or folder by its absolute,
// normal path (so that data/utd and ./data/utd are one input), anything
// else (sim:..., bag:...) as it is named.
std::string cachedName(const SequenceOpener& s) {
  std::error_code ec;
  if (s.name.find(':') != std::string::npos || !fs::exists(s.name, ec)) return s.name;
  const fs::path p = fs::weakly_canonical(fs::absolute(s.name, ec), ec);
  return ec ? s.name : p.string();
}

}  // namespace

fs::path FeatureCache::fileFor(const SequenceOpener& s) const {
  const std::string name = cachedName(s);
  std::string stem;
  for (const char c : name.substr(name.size() > 48 ? name.size() - 48 : 0))
    stem += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
  return dir_ / (stem + "." + hex16(digest(name)) + ".features");
}

std::optional<CachedSequence> FeatureCache::load(const SequenceOpener& s) const {
  if (s.identity.empty())
    throw InvalidArgument(s.name + ": has no identity to cache its features by (a live sensor?)");
  const fs::path file = fileFor(s);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  const std::string bytes = readWhole(file);
  Reader r(bytes, file.string());
  char magic[8];
  r.array(magic, 8, "magic");
  if (std::memcmp(magic, kFileMagic, 8) != 0) r.fail("magic", "not ADHUCFC1");
  if (bytes.size() < 16) r.fail("checksum", "the file ends early");
  std::uint64_t sum;
  std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
  if (sum != digest(std::string_view(bytes).substr(0, bytes.size() - 8)))
    r.fail("checksum", "the bytes do not match their checksum (damaged or cut short)");
  Reader body(std::string_view(bytes).substr(0, bytes.size() - 8), file.string());
  body.array(magic, 8, "magic");
  const json header = files::parseJsonText(body.text("header", 1 << 20), file.string(), 8);
  if (!header.is_object()) body.fail("header", "not an object");
  auto text = [&](const char* k) {
    const auto it = header.find(k);
    if (it == header.end() || !it->is_string()) body.fail(std::string("header.") + k, "no text");
    return it->get<std::string>();
  };
  // Counts a run can reach: at most 2^40 (a year of frames at 30 Hz is 2^30).
  auto count = [&](const char* k) {
    const auto it = header.find(k);
    if (it == header.end() || !it->is_number_integer() || it->get<std::int64_t>() < 0 ||
        it->get<std::int64_t>() > (std::int64_t{1} << 40))
      body.fail(std::string("header.") + k, "not a count from 0 to 2^40");
    return it->get<std::int64_t>();
  };
  const std::string sequence = text("sequence"), identity = text("identity"), key = text("key");
  CachedSequence c;
  c.stats.frames = count("frames");
  c.stats.features = count("features");
  const auto ms = header.find("pipeline_ms");
  if (ms == header.end() || !ms->is_number() || !(ms->get<double>() >= 0) ||
      !(ms->get<double>() < 1e15))
    body.fail("header.pipeline_ms", "not a time in milliseconds");
  c.stats.pipelineMs = ms->get<double>();
  if (sequence != cachedName(s))
    body.fail("header.sequence", "made for " + sequence + ", not " + cachedName(s));
  if (identity != s.identity)
    body.fail("header.identity", "made from an input that has changed since (" + identity +
                                     ", now " + s.identity + ")");
  if (key != keyDigest_)
    body.fail("header.key", "made for another collection than this folder's cache.json");
  const auto n = body.get<std::uint32_t>("instances");
  const int channels = features::histogramChannels(features::representationNamed(key_.representation));
  for (std::uint32_t i = 0; i < n; ++i) c.instances.push_back(readInstance(body, s, channels));
  if (!body.done()) body.fail("instances", "bytes after the last instance");
  return c;
}

void FeatureCache::store(const SequenceOpener& s, const CachedSequence& c) const {
  if (s.identity.empty())
    throw InvalidArgument(s.name + ": has no identity to cache its features by (a live sensor?)");
  Writer w;
  w.array(kFileMagic, 8);
  const json header{{"sequence", cachedName(s)},
                    {"identity", s.identity},
                    {"key", keyDigest_},
                    {"frames", c.stats.frames},
                    {"pipeline_ms", c.stats.pipelineMs},
                    {"features", c.stats.features}};
  w.text(header.dump());
  w.put(std::uint32_t(c.instances.size()));
  for (const auto& in : c.instances) writeInstance(w, in);
  w.put(digest(w.bytes()));
  writeFileAtomically(fileFor(s), w.bytes());
}

std::vector<SequenceOpener> shardOf(const std::vector<SequenceOpener>& sequences,
                                    std::size_t index, std::size_t count) {
  if (count == 0 || index >= count)
    throw InvalidArgument("shard " + std::to_string(index) + "/" + std::to_string(count) +
                          ": needs 0 <= I < N");
  std::vector<SequenceOpener> out;
  for (std::size_t i = index; i < sequences.size(); i += count) out.push_back(sequences[i]);
  return out;
}

}  // namespace adhuc::recognition
