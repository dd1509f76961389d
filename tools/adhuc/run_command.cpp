// adhuc run and adhuc demo: streaming recognition. Each person's current
// activity is the model's answer for the bag of words of that person's
// features over a sliding window of recent frames (docs/recognition.md).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

#ifndef ADHUC_DEFAULT_ACTIVITY_MODEL
#define ADHUC_DEFAULT_ACTIVITY_MODEL ""
#endif
#ifndef ADHUC_INSTALLED_MODELS
#define ADHUC_INSTALLED_MODELS "share/adhuc/models"
#endif

namespace adhuc::cli {

namespace fs = std::filesystem;

namespace {

// The shipped model: $ADHUC_ACTIVITY_MODEL, else beside an installed program
// (BIN/../share/adhuc/models), else in the source tree this was built from.
std::string defaultActivityModel() {
  if (const char* env = std::getenv("ADHUC_ACTIVITY_MODEL"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> tried;
  if (!ec)
    tried.push_back(exe.parent_path().parent_path() / ADHUC_INSTALLED_MODELS / "activity_sim.json");
  tried.emplace_back(ADHUC_DEFAULT_ACTIVITY_MODEL);
  for (const auto& p : tried)
    if (!p.empty() && fs::is_regular_file(p, ec)) return p.string();
  std::string where;
  for (const auto& p : tried) where += (where.empty() ? "" : ", ") + p.string();
  usageError("no default activity model (looked in " + where +
             "; set ADHUC_ACTIVITY_MODEL or pass --model MODEL)");
}

// The JSON lines' format key: a reader checks it (docs/formats.md).
constexpr const char* kRunLineFormat = "adhuc-run/2";

struct RunOptions {
  std::string source, model, draw, video, jsonOut, stats;
  int window = 90;                // frames of features per decision: 3 s at 30 Hz
  double paceHz = 0;              // --pace: play the source live at this rate
  std::size_t queue = 4;          // --queue: FrameFeed::Parameters::capacity
  double statsEveryS = 10.0;      // --stats-every
  bool progress = false;          // a line on stderr every 100 frames (demo)
  std::int64_t totalFrames = -1;  // --total-frames
  int threads = 1;                // --threads: PipelineParameters::threads
  PipelineOptions pipeline;
};

// Nearest rank, as LatencyHistogram: the smallest value with at least q of
// the values at or below it.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const double rank = std::ceil(q * double(v.size()));
  const auto k = std::size_t(std::clamp(rank - 1.0, 0.0, double(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

// The whole run's latencies, in constant memory (a run may last for days):
// 0.25 ms buckets up to 10 s, and one for anything slower.
class LatencyHistogram {
 public:
  void add(double ms) {
    const double b = std::max(ms, 0.0) / kBucketMs;
    ++counts_[b < double(kBuckets) ? std::size_t(b) : kBuckets];
    ++total_;
  }
  // The bucket's upper edge: "at most this".
  double percentile(double q) const {
    if (total_ == 0) return 0;
    const auto want = std::uint64_t(std::ceil(q * double(total_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i <= kBuckets; ++i)
      if ((seen += counts_[i]) >= std::max<std::uint64_t>(want, 1))
        return i == kBuckets ? std::numeric_limits<double>::infinity() : double(i + 1) * kBucketMs;
    return std::numeric_limits<double>::infinity();
  }

 private:
  static constexpr double kBucketMs = 0.25;
  static constexpr std::size_t kBuckets = 40000;
  std::vector<std::uint64_t> counts_ = std::vector<std::uint64_t>(kBuckets + 1, 0);
  std::uint64_t total_ = 0;
};

double residentMiB() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// --stats FILE: one CSV row per interval, flushed as it is written, so that a
// run stopped half way keeps what it measured (a log, not a data file).
class StatsLog {
 public:
  // A regular file is truncated and written in place (a log: what a killed
  // run measured stays); a FIFO, a device or '-' is written through.
  StatsLog(const std::string& path, double everyS) : everyS_(everyS) {
    if (path.empty()) return;
    OutputTarget t;
    try {
      t = resolveOutput(path);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--stats ") + e.what());
    }
    fd_ = t.kind == OutputKind::Replace
              ? ::open(t.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)
              : openWriteThrough(t);
    if (fd_ < 0) throw Error(path + ": cannot write the statistics: " + std::strerror(errno));
    path_ = path;
    put("elapsed_s,frames_read,frames_processed,dropped,late,queued,most_queued,"
        "latency_ms_p50,latency_ms_p99,latency_ms_max,process_ms_mean,resident_mib,people,"
        "features\n");
  }
  ~StatsLog() {
    if (fd_ >= 0) ::close(fd_);
  }
  StatsLog(const StatsLog&) = delete;
  StatsLog& operator=(const StatsLog&) = delete;
  void frame(double latencyMs, double processMs, std::size_t features) {
    latency_.push_back(latencyMs);
    processMs_ += processMs;
    features_ += features;
  }
  void maybeWrite(const FrameFeed& feed, std::size_t people, bool last = false) {
    if (fd_ < 0) return;
    const double t = secondsSince(start_);
    if (!last && t < nextS_) return;
    nextS_ = t + everyS_;
    const auto c = feed.counts();
    std::ostringstream out_;
    out_ << std::fixed << std::setprecision(1) << t << "," << c.read << "," << c.delivered << ","
         << c.dropped << "," << c.late << "," << c.queued << "," << c.mostQueued << ","
         << std::setprecision(2) << percentile(latency_, 0.5) << "," << percentile(latency_, 0.99)
         << "," << (latency_.empty() ? 0.0 : *std::max_element(latency_.begin(), latency_.end()))
         << "," << (latency_.empty() ? 0.0 : processMs_ / double(latency_.size())) << ","
         << std::setprecision(1) << residentMiB() << "," << people << "," << features_ << "\n";
    put(out_.str());
    latency_.clear();
    processMs_ = 0;
    features_ = 0;
  }

 private:
  static double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }
  void put(const std::string& s) {
    for (std::size_t done = 0; done < s.size();) {
      const ssize_t n = ::write(fd_, s.data() + done, s.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw Error(path_ + ": cannot write the statistics (" +
                    (n < 0 ? std::strerror(errno) : "no progress") + ")");
      done += std::size_t(n);
    }
  }
  int fd_ = -1;
  std::string path_;
  double everyS_, nextS_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::vector<double> latency_;  // this interval's
  double processMs_ = 0;
  std::uint64_t features_ = 0;
};

// One frame's JSON line (docs/formats.md, "adhuc run"): every person in
// view with their activity (null until their window holds a feature) and
// the model's score per activity.
nlohmann::json frameLine(const FrameResult& r, const std::string& sequence, const Pipeline& pipe,
                         std::optional<std::int64_t> dropped) {
  nlohmann::json line{{"format", kRunLineFormat},
                      {"sequence", sequence},
                      {"frame", r.frame},
                      {"people", nlohmann::json::array()}};
  if (dropped) line["dropped"] = *dropped;  // so far
  for (const auto& person : r.people) {
    if (person.region < 0) continue;
    const auto& reg = r.regions[std::size_t(person.region)];
    const auto& a = *person.activity;
    nlohmann::json j{{"id", reg.id},
                     {"box", {reg.box.x, reg.box.y, reg.box.width, reg.box.height}},
                     {"center", {reg.centroid[0], reg.centroid[1], reg.centroid[2]}},
                     {"activity", a.label.empty() ? nullptr : nlohmann::json(a.label)}};
    if (!a.scores.empty()) {
      nlohmann::json sc = nlohmann::json::object();
      for (std::size_t k = 0; k < a.scores.size(); ++k) sc[pipe.activities()[k]] = a.scores[k];
      j["scores"] = sc;
    }
    j["window_features"] = a.windowFeatures;
    j["window_fill"] = a.windowFill;
    line["people"].push_back(j);
  }
  return line;
}

// Where a run's results go: JSON lines (stdout or --json), pictures
// (--draw), the video (--video), each written as the frames come.
class RunWriter {
 public:
  explicit RunWriter(const RunOptions& o) : o_(o) {
    if (!o.video.empty()) {
      try {
        videoTarget_ = resolveOutput(o.video);  // a folder, a block device: refused here
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(std::string("--video ") + e.what());
      }
    }
    if (!o.draw.empty()) createDrawFolder(o.draw);
    // --json: written as it goes (a live run may last for days), and in
    // place only when the run ends well.
    if (!o.jsonOut.empty()) json_.emplace(o.jsonOut);
  }
  void write(const nlohmann::json& line, const RgbdFrame& frame, const FrameResult& r,
             std::size_t sequence) {
    if (json_)
      json_->write(line.dump() + "\n");
    else
      std::cout << line.dump() << "\n";
    if (o_.draw.empty() && o_.video.empty()) return;
    const cv::Mat img = annotated(frame, r);
    if (!o_.draw.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "s%03zu_%06lld.png", sequence,
                    static_cast<long long>(frame.index));
      const auto file = fs::path(o_.draw) / name;
      if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write");
    }
    if (o_.video.empty()) return;
    if (!video_.isOpened()) {
      videoStaging_.emplace(partialVideo());
      video_.open(partialVideo().string(), cv::CAP_OPENCV_MJPEG,
                  cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                  frame.camera.fps > 0 ? frame.camera.fps : 30.0, img.size());
      if (!video_.isOpened()) throw Error(o_.video + ": cannot write the video");
    }
    video_.write(img);
  }
  void commit() {
    if (video_.isOpened()) {
      video_.release();
      std::error_code ec;
      if (videoTarget_->kind == OutputKind::Replace)
        fs::rename(partialVideo(), videoTarget_->path, ec);  // the finished video appears at once
      else
        copyFileThrough(partialVideo(), o_.video);  // a FIFO, a device, standard output
      if (ec) {
        fs::remove(partialVideo(), ec);
        throw Error(o_.video + ": cannot write the video (" + ec.message() + ")");
      }
      fs::remove(partialVideo(), ec);
      videoStaging_.reset();
    }
    if (json_) json_->commit();
  }
  // A run that ends with an error leaves no partial video behind.
  ~RunWriter() {
    if (!videoStaging_) return;
    if (video_.isOpened()) video_.release();
    std::error_code ec;
    fs::remove(partialVideo(), ec);
  }
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

 private:
  // OpenCV writes a video to a file it can seek in: beside the video it
  // replaces, or for a FIFO, a device or standard output in the temporary
  // folder, copied through at the end.
  fs::path partialVideo() const {
    const auto& t = *videoTarget_;
    if (t.kind != OutputKind::Replace)
      return fs::temp_directory_path() / ("adhuc-video-" + std::to_string(::getpid()) + ".avi");
    return t.path.parent_path() / ("." + t.path.filename().string() + ".partial.avi");
  }
  static void createDrawFolder(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      throw InvalidArgument("--draw " + dir + ": cannot make a folder there" +
                            (ec ? " (" + ec.message() + ")" : " (it is not a folder)"));
  }
  const RunOptions& o_;
  std::optional<OutputTarget> videoTarget_;
  std::optional<AtomicFileWriter> json_;
  cv::VideoWriter video_;
  std::optional<StagingGuard> videoStaging_;  // removed on SIGINT/SIGTERM/SIGHUP too
};

// The frame feed's parameters: a live source (a sensor, or --pace) is one
// stream whose frames are dropped, and counted, when the engine falls
// behind; a recording is read as fast as the engine goes, and nothing is
// dropped.
FrameFeed::Parameters feedParameters(const RunOptions& o, bool live) {
  FrameFeed::Parameters fp;
  fp.capacity = o.queue;
  fp.paceHz = o.paceHz;
  fp.whenFull = live ? FrameFeed::WhenFull::DropQueued : FrameFeed::WhenFull::Wait;
  fp.continuous = live;
  fp.framesPerSequence = o.pipeline.maxFrames;
  fp.totalFrames = o.totalFrames;
  return fp;
}

void printSummary(std::int64_t frames, double ms, bool live, const LatencyHistogram& latencies,
                  const FrameFeed::Counts& c) {
  std::cerr << "run: " << frames << " frames, " << std::fixed << std::setprecision(2)
            << (frames ? ms / double(frames) : 0.0) << " ms per frame ("
            << (ms > 0 ? 1000.0 * double(frames) / ms : 0.0) << " frames/s), the whole pipeline";
  // (Read ahead from a file, a frame waits in the queue by design: its
  // latency says nothing.)
  if (live)
    std::cerr << "; latency from arrival to answer: median " << latencies.percentile(0.5)
              << " ms, 99th percentile " << latencies.percentile(0.99) << " ms; " << c.dropped
              << " of " << c.read << " frames dropped";
  if (c.late) std::cerr << "; " << c.late << " frames came from the source after their time";
  std::cerr << "\n";
}

// Streams the source through the library's Pipeline (one per sequence of a
// recording, one for a live stream): a JSON line per frame, pictures if
// asked. With --threads 2 a result comes out one frame after its frame went
// in; the lines are the same.
int runStream(const RunOptions& o, const DeviceSelection& device) {
  const auto model = recognition::ActivityModel::load(o.model);
  PipelineParameters pp = pipelineParameters(o.pipeline, /*localization=*/false);
  pp.windowFrames = o.window;
  pp.threads = o.threads;
  auto sequences = limit(openSequences(o.source, o.pipeline.split), o.pipeline);
  if (sequences.empty()) usageError("run: '" + o.source + "' holds no sequence");
  const bool live = o.paceHz > 0 || isLiveSource(o.source);
  pp.forgetUnseen = live;
  auto backend = makeBackend(device);
  std::cerr << "run: " << backend->description() << "; model " << model.name
            << (o.threads > 1 ? "; " + std::to_string(o.threads) + " threads" : "") << "\n";
  if (live)
    std::cerr << "run: a live stream"
              << (o.paceHz > 0 ? " played at " + std::to_string(o.paceHz) + " frames/s" : "")
              << ": when the engine falls behind, the queued frames (at most " << o.queue
              << ") are dropped and counted\n";
  if (live) {  // every kernel built before the first frame, not on it
    const auto t0 = std::chrono::steady_clock::now();
    const int n = Pipeline(model, *backend, pp).warmUp();
    const long ms = std::lround(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (n > 0)  // the CPU reference builds nothing (Pipeline::warmUp), as adhuc_node says it
      std::cerr << "run: kernels built on " << n << " simulated frames in " << ms << " ms\n";
  }
  RunWriter writer(o);
  StatsLog stats(o.stats, o.statsEveryS);
  std::int64_t frames = 0;
  double ms = 0;
  LatencyHistogram latencies;
  FrameFeed feed(sequences, feedParameters(o, live));
  std::optional<Pipeline> pipe;
  std::size_t current = 0, people = 0;  // people: the tracks of the last frame
  // The frames in flight (threads = 2): their arrival and sequence.
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::size_t>> inFlight;
  const auto started = std::chrono::steady_clock::now();
  auto emit = [&](std::optional<FrameResult> r) {
    if (!r) return;
    const auto [arrived, s] = inFlight.front();
    inFlight.pop_front();
    ms += r->ms.totalMs();
    ++frames;
    const auto dropped = live ? std::optional(feed.counts().dropped) : std::nullopt;
    writer.write(frameLine(*r, sequences[s].name, *pipe, dropped), *r->input, *r, s);
    // From the frame's arrival to its answer: queueing included.
    const double latencyMs = msSince(arrived);
    latencies.add(latencyMs);
    stats.frame(latencyMs, r->ms.totalMs(), r->features.size());
    people = r->people.size();
    stats.maybeWrite(feed, people);
    if (o.progress && frames % 100 == 0)
      std::cerr << "run: " << frames << " frames (" << std::lround(msSince(started) / 1000.0)
                << " s)\n";
  };
  while (auto arrival = feed.next()) {
    const std::size_t s = arrival->sequence;
    if (!pipe || (!live && s != current)) {
      if (pipe) emit(pipe->flush());
      pp.sourceFrames = sequences[s].frames;
      pipe.emplace(model, *backend, pp);
    }
    current = s;
    inFlight.emplace_back(arrival->arrived, s);
    emit(pipe->push(std::move(arrival->frame)));
  }
  if (pipe) emit(pipe->flush());
  stats.maybeWrite(feed, people, true);
  writer.commit();
  printSummary(frames, ms, live, latencies, feed.counts());
  return 0;
}

}  // namespace

int cmdRun(const std::vector<std::string>& args, const DeviceSelection& device) {
  RunOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o.pipeline, "run")) continue;
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) usageError("run: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--model")
      o.model = value();
    else if (a == "--draw")
      o.draw = value();
    else if (a == "--video")
      o.video = value();
    else if (a == "--json")
      o.jsonOut = value();
    else if (a == "--stats")
      o.stats = value();
    else if (a == "--stats-every")
      o.statsEveryS = double(parseNumber(a, value(), 1, 86400));
    else if (a == "--total-frames")
      o.totalFrames = std::int64_t(parseNumber(a, value(), 1, kMaxFrames));
    else if (a == "--pace")
      o.paceHz = double(parseNumber(a, value(), 1, 10000));
    else if (a == "--queue")
      o.queue = std::size_t(parseNumber(a, value(), 1, 1000));
    else if (a == "--threads") {
      o.threads = int(parseNumber("run: --threads", value(), 1, 2));
    } else if (a == "--window")
      o.window = int(parseNumber(a, value(), 1, 100000));
    else if (!a.starts_with("-") && o.source.empty())
      o.source = a;
    else
      usageError("run: unknown option '" + a + "'");
  }
  if (o.source.empty()) usageError("run: needs a source");
  if (o.model.empty()) o.model = defaultActivityModel();
  return runStream(o, device);
}

int cmdDemo(const std::vector<std::string>& args, const DeviceSelection& device) {
  RunOptions o;
  o.source = "sim:paper:2026";
  o.video = "adhuc_demo.avi";
  o.jsonOut = "adhuc_demo.jsonl";
  o.pipeline.maxFrames = 600;  // 20 s
  o.progress = true;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if ((a == "--model" || a == "--video" || a == "--source" || a == "--json") &&
        i + 1 < args.size())
      (a == "--model"   ? o.model
       : a == "--video" ? o.video
       : a == "--json"  ? o.jsonOut
                        : o.source) = args[++i];
    else if (a == "--frames" && i + 1 < args.size())
      o.pipeline.maxFrames = std::int64_t(parseNumber(a, args[++i], 1, kMaxFrames));
    else
      usageError("demo: unknown option '" + a + "'");
  }
  if (o.model.empty()) o.model = defaultActivityModel();
  if (!fs::exists(o.model))
    throw Error("demo: the model '" + o.model +
                "' is missing (models/README.md says how to train the shipped one)");
  std::cerr << "demo: a simulated Simon Says scene (" << o.source << ", " << o.pipeline.maxFrames
            << " frames) with the shipped model " << o.model << "\n";
  const int rc = runStream(o, device);
  std::cerr << "demo: wrote " << o.video << " (annotated video) and " << o.jsonOut
            << " (each person's activity per frame, JSON lines)\n";
  return rc;
}

}  // namespace adhuc::cli
