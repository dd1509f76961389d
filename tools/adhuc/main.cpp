// adhuc: the engine's command-line program, built on the public API only.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"

namespace {

constexpr const char* kUsage =
    R"(usage: adhuc [--device cpu|opencl|opencl:N|auto] [--on-device-error fail|cpu] <command> [options]

  --on-device-error cpu   if the OpenCL device fails mid-run, say so and go on with the
                          CPU reference (same results, slower); default fail: stop with
                          the device's error (also ADHUC_ON_DEVICE_ERROR)

commands:
  devices                 list the OpenCL platforms and devices, and the default choice
  conformance [--seed S] [--random-cases N] [--operation NAME] [--max-operations N]
                          run every operation on the CPU reference and on the OpenCL
                          device, compare whole outputs byte for byte; exit 1 on any
                          difference, 2 when no OpenCL device can be used
  conformance --list      the operations' names, one a line
  dataset check DIR       read a whole ARMI dataset (every frame decoded), print a
                          summary; exit 1 naming the file and field of the first defect
  import utd-mhad DEPTH_FOLDER OUT [--train-subjects 1,3,5,7] [--test-subjects 2,4,6,8]
                          turn UTD-MHAD's aA_sS_tT_depth.mat files into a depth-only
                          ARMI dataset (standard split: odd subjects train); other
                          subject lists make a validation split (docs/recognition.md)
  sim [--preset easy|paper|hard|contact] [--seed N] [--out DIR | --bag FILE | --preview PNG]
      [--benchmark] [--players N] [--rounds N] [--no-screens] [--no-robot] [--no-furniture]
      [--no-illumination-change] [--static-camera] [--no-sensor-noise] [--player-occlusion]
      [--contact CASE]    (CASE: in-front-of-desk, behind-desk, beside-desk, leaning-on-desk,
                          in-front-of-screen, behind-screen, beside-screen, beside-person,
                          behind-person; docs/simulator.md "Contact cases")
                          simulate a Simon Says scene: stream it and report frames/s,
                          write it as an ARMI dataset (--out) or a ROS bag (--bag, as
                          convert writes it), picture frames (--preview),
                          or write the standard benchmark (--benchmark --out DIR)
  convert SOURCE OUT.bag [--frames N] [--depth-encoding 32FC1|16UC1] [--lz4]
      [--depth-topic T] [--color-topic T] [--camera-info-topic T] [--frame-id ID]
      [--start-stamp SECONDS]
                          write one sequence of any source as a ROS 1 bag: depth (32FC1
                          metres, exact; or 16UC1 millimetres), camera_info per frame,
                          rgb8 color where the source has it; uncompressed, or LZ4
                          chunks (--lz4; docs/ros.md)
  track SOURCE [--out TRACKS.json] [--draw DIR] [--rejector SPEC] [--frames N] [--split S]
                          find and follow every person: per frame each person's id, box
                          and 3D centre as JSON (stdout or --out); --draw writes pictures
  eval-tracking SOURCE [--json FILE] [--false-reports F.csv] [--births F.csv]
      [--rejector SPEC] [--frames N] [--split train|test|all]
                          score localization + tracking against ground truth: precision,
                          recall, MOTA, IDF1, identity switches, rejections per stage and
                          time per stage; --false-reports F.csv lists every report matched
                          to nobody (sequence, frame, id, what it shows, box, centroid);
                          --births F.csv every person's first report (what it shows,
                          whether it is false, the HOG margins it was confirmed on)
  train-rejector SOURCE -o MODEL.json [--every N] [--name NAME] [--split train|test|all]
      [--depth] [--nobody SOURCE]... [--negatives-beside-people]
                          train the HOG rejector's linear SVM on a labelled source's
                          candidates (default split: train); --depth: the depth-only
                          frames' rejector (HOG of the depth window, no color needed);
                          --nobody: a recording of a room without people, every
                          candidate in it a negative; --negatives-beside-people
                          (simulated sources; tried, not kept): the room and furniture
                          beside people are negatives too
  train-baseline SOURCE -o MODEL.json [--every N] [--name NAME] [--split train|test|all]
                          train the baseline localizer's sliding-window person model
                          (Dalal and Triggs: labelled people and their mirror images,
                          random then hard negatives; default split: train)
  features SOURCE [--out FILE] [--format text|binary] [--draw DIR] [--json SUMMARY]
      [--no-descriptors] [--compare-whole-frame] [--threshold T] [--alpha A]
                          each person's human-centred features and HOG3D descriptors
                          (docs/formats.md); --draw pictures them (the paper's Fig. 5h);
                          --compare-whole-frame also runs a whole-frame cuboid detector
  features SOURCE --representation NAME --out DIR [--shard I/N] [--workers N]
      [--delta M] [--sigma0 S] [--cuboid-side N] [--harris-side N] [--split ...]
                          a feature cache: every sequence's instances and descriptors,
                          one file each, as train and eval collect them; --shard I/N
                          (I from 0) takes sequences I, I+N, ...; a rerun extracts
                          only what is missing (docs/cluster.md)
  train SOURCE -o MODEL [--split train|test|all] [--words N] [--samples N]
      [--iterations N] [--seed S] [--name NAME] [--workers N]
      [--representation NAME] [--delta M] [--sigma0 S] [--cuboid-side N] [--harris-side N]
      [--features DIR] [--temporal-pyramid L[,L...]] [--folds-by group|instance]
                          learn the codebook and the one-vs-all chi-squared SVMs from
                          the instances of a labelled source (default split: train);
                          --representation: adhuc (default); the whole-frame baselines
                          depth-cuboid, color-cuboid, depth-harris3d, color-harris3d,
                          4d-lst, dstip, dlmc-stip; the ablations adhuc-no-pass-through,
                          adhuc-fixed-support, adhuc-intensity, adhuc-depth;
                          the model remembers it for eval and run;
                          --delta: the pass-through half-width (paper: 0.25 m);
                          --sigma0: eq. (11)'s description scale, the support's side
                          sigma0 sigma / z_s (paper: 8); --cuboid-side: the
                          whole-frame cuboids' side in sigmas (Dollar et al.: 6);
                          --harris-side: the Harris3D points' descriptor side in
                          sigma_l (Laptev et al.: 18; also dlmc-stip's);
                          --temporal-pyramid: histograms over 2^l time cells at each
                          of L levels (1, the paper's one bag, by default); a list
                          is chosen from by cross-validation on the training split;
                          --folds-by: its folds keep a subject's (else a sequence's)
                          instances together (group, default) or not (instance)
  eval SOURCE --model MODEL [--json FILE] [--confusion PNG] [--split S] [--workers N]
      [--features DIR]
                          the paper's Table I for a labelled source (default split:
                          test): per-activity and overall accuracy, frames/s
                          (sequences run on --workers threads, default one per core;
                          frames/s is per stream: --workers 1 for one stream alone)
  compare SOURCE [--representations A,B,..] [--json FILE] [--chart PNG] [--words N]
      [--frames N] [--sequences N] [--workers N] [--features DIR]
                          Table I: train every representation (default: all) on the
                          source's training split and evaluate it on its test split,
                          the same codebook size and SVM protocol, in one run;
                          every row is paired with AdHuC's (McNemar's exact test);
                          --features DIR: each row's cache in DIR/NAME, so an
                          interrupted run resumes where it stopped
  paired A.json B.json [--rows NAME,NAME]
                          two rows of eval or compare JSON files (--rows: which, in
                          compare files of several) paired on their common test
                          instances: how many only each got right, McNemar's p
  run SOURCE [--model MODEL] [--window FRAMES] [--json FILE] [--draw DIR] [--video FILE.avi]
                          streaming recognition: each person's activity over the last
                          FRAMES frames (default 90), as JSON lines; --draw/--video
                          draw box, identity, activity and features; the model
                          defaults to $ADHUC_ACTIVITY_MODEL, else the shipped one
      [--pace HZ] [--queue N] [--total-frames N] [--stats FILE.csv] [--stats-every SECONDS]
                          --pace plays the source as a live sensor at HZ (an openni2
                          device is live anyway): the frames are one stream, and
                          when the engine falls behind the oldest of N (default 4)
                          queued frames is dropped and counted; --stats writes
                          throughput, drops, latency and memory every 10 s;
                          --total-frames stops after N frames in all
  demo [--frames N] [--video FILE.avi] [--model MODEL]
                          the main job: simulate a Simon Says scene, recognize every
                          player with the shipped model, write adhuc_demo.avi and
                          adhuc_demo.jsonl
  version                 print the version

Outputs: a file output may be '-' (standard output; the report then goes to
standard error), a symlink (followed), a FIFO or a device (written through);
an existing file is replaced only when the command ends well (docs/formats.md).
Common options: --frames N (per sequence), --sequences N (the first N), --split,
--localizer adhuc|baseline (baseline: HOG sliding windows, 800 per frame; train,
eval and compare also take paper: the baseline for the whole-frame
representations, AdHuC's own for AdHuC, as in the paper's Table I),
--confirm N (hits in a row before a new person is reported; default 5, 1 for a
single point cloud), --body-depth M and --last-person-merge M (the engine
localizer's person-aware cut and merge, default 0.5 and 0.3 m, 0 turns each
off; docs/localization.md; a model does not remember them), --sudden-growth F
(a person's candidate grown more than F times in one frame is cut to the
person's last extent; default 3, 0 turns it off), --contact-slices N (a
refused candidate wider than a person is tried again as person-wide slices
around its N highest heads: someone touching a desk or a screen; default 3, 0
turns it off), --fragment-share S (an accepted candidate with fewer than S
of the points of a larger one it lies against joins it: an arm cut off by a
depth jump; default 0.15, 0 turns it off), --hidden-birth M
(no new person is born inside the box of a person at least M nearer; default
0.5 m, 0 turns it off), --birth-margin S (a new person is reported only when
the mean HOG margin of its confirming frames is at least S; default 0.3 with
the shipped rejector, off with any other unless given; 0 turns it off).
SOURCE: sim:PRESET[:SEED[-LAST]] (easy, paper, hard), sim:benchmark, an ARMI dataset
folder, a .pcd file, a folder of .pcd files or of PCL grabber frames, an .oni file,
or openni2[:URI] for a live device; depth-only:SOURCE reads any of them without
its color.
--rejector SPEC: sim (the shipped model, default), opencv (OpenCV's pedestrian
model), pcl:YAML (PCL's trained SVM), a model file from train-rejector, or none.
--depth-rejector SPEC: the rejector of frames without color: sim-depth (the
shipped model, default), a model file from train-rejector --depth, or none.
--baseline-model SPEC: the baseline's sliding-window model: sim (the shipped
model, trained on simulated scenes, default), opencv (OpenCV's pedestrian model,
for real video) or a model file from train-baseline; a recognition model
trained with the baseline must be run with the same one.

The device can also be chosen with the environment variable ADHUC_DEVICE;
--device wins over it. Default: auto (OpenCL where a device exists, else the
CPU reference, and the program says which ran).
)";

struct Args {
  std::string device;         // empty: from the environment
  std::string onDeviceError;  // empty: from the environment, else fail
  std::string command;
  std::vector<std::string> rest;
};

}  // namespace

namespace adhuc::cli {
[[noreturn]] void usageError(const std::string& message) {
  std::cerr << "adhuc: " << message << "\n\n" << kUsage;
  std::exit(64);
}

std::uint64_t parseNumber(const std::string& option, const std::string& value, std::uint64_t lo,
                          std::uint64_t hi) {
  bool ok = false;
  std::uint64_t v = 0;
  try {
    std::size_t used = 0;
    // Digits only: stoull would take "-1" as 2^64 - 1, and " 7" or "+7".
    ok = !value.empty() &&
         std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (ok) v = std::stoull(value, &used);
    ok = ok && used == value.size() && v >= lo && v <= hi;
  } catch (const std::exception&) {  // out_of_range: more than 2^64 - 1
    ok = false;
  }
  if (ok) return v;
  if (hi == std::numeric_limits<std::uint64_t>::max())
    usageError(option + " needs an integer of at least " + std::to_string(lo) + ", got '" + value +
               "'");
  usageError(option + " needs an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
             ", got '" + value + "'");
}

std::vector<std::string> splitList(const std::string& value) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at <= value.size();) {
    const std::size_t comma = std::min(value.find(',', at), value.size());
    out.push_back(value.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

double parseReal(const std::string& option, const std::string& value) {
  try {
    std::size_t used = 0;
    const double d = std::stod(value, &used);
    if (used == value.size() && std::isfinite(d)) return d;
  } catch (const std::exception&) {
  }
  usageError(option + " needs a number, got '" + value + "'");
}
}  // namespace adhuc::cli

namespace {
using adhuc::cli::parseNumber;
using adhuc::cli::usageError;

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--device") {
      if (i + 1 >= argc) usageError("--device needs a value");
      a.device = argv[++i];
    } else if (s.starts_with("--device=")) {
      a.device = s.substr(9);
    } else if (s == "--on-device-error") {
      if (i + 1 >= argc) usageError("--on-device-error needs fail or cpu");
      a.onDeviceError = argv[++i];
    } else if (s == "-h" || s == "--help" || s == "help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a.command.empty() && !s.starts_with("-")) {
      a.command = s;
    } else {
      a.rest.push_back(s);
    }
  }
  if (a.command.empty()) usageError("no command given");
  return a;
}

adhuc::DeviceSelection selection(const Args& a) {
  auto s = adhuc::DeviceSelection::fromEnvironment();  // ADHUC_DEVICE, ADHUC_ON_DEVICE_ERROR
  if (!a.device.empty()) {
    const auto policy = s.onDeviceError;
    s = adhuc::DeviceSelection::parse(a.device);
    s.onDeviceError = policy;
  }
  if (!a.onDeviceError.empty())
    s.onDeviceError = adhuc::DeviceSelection::parsePolicy(a.onDeviceError);
  return s;
}

int cmdDevices(const Args& a) {
  const adhuc::DeviceListing listing = adhuc::listOpenClDevices();
  if (listing.devices.empty()) {
    std::cout << "OpenCL: none (" << listing.problem << ")\n";
  } else {
    std::cout << "OpenCL devices:\n";
    for (const auto& d : listing.devices)
      std::cout << "  opencl:" << d.index << "  " << d.name << "\n"
                << "            platform: " << d.platform << " (" << d.platformVersion << ")\n"
                << "            type: " << d.type << ", " << d.computeUnits << " compute units, "
                << (d.globalMemoryBytes >> 20) << " MiB, " << d.version << ", driver "
                << d.driverVersion << "\n";
    if (!listing.problem.empty()) std::cout << "  (also: " << listing.problem << ")\n";
  }
  std::cout << "cpu       CPU reference (scalar C++), always available\n";
  const auto sel = selection(a);
  const auto backend = adhuc::makeBackend(sel);
  std::cout << "--device " << sel.toString() << " runs: " << backend->description() << "\n";
  return 0;
}

int cmdConformance(const Args& a) {
  adhuc::conformance::Options options;
  for (std::size_t i = 0; i < a.rest.size(); ++i) {
    const std::string& s = a.rest[i];
    if ((s == "--seed" || s == "--random-cases") && i + 1 < a.rest.size()) {
      if (s == "--seed")
        options.seed = parseNumber(s, a.rest[++i], 0, adhuc::cli::kNoLimit);
      else
        options.randomCases = int(parseNumber(s, a.rest[++i], 0, 100000));
    } else if (s == "--operation" && i + 1 < a.rest.size()) {
      options.operation = a.rest[++i];
    } else if (s == "--max-operations" && i + 1 < a.rest.size()) {
      options.maxOperations = double(parseNumber(s, a.rest[++i], 1, adhuc::cli::kMaxFrames));
    } else if (s == "--list" && a.rest.size() == 1) {
      for (const auto& name : adhuc::conformance::operationNames()) std::cout << name << "\n";
      return 0;
    } else {
      usageError("conformance: unknown option '" + s + "'");
    }
  }
  auto sel = selection(a);
  if (sel.kind == adhuc::DeviceSelection::Kind::Cpu) {
    std::cerr << "adhuc conformance: --device cpu names the reference itself; conformance "
                 "compares the CPU reference with an OpenCL device (opencl or opencl:N)\n";
    return 2;
  }
  // Conformance is about a device: never fall back to comparing the CPU with itself.
  if (sel.kind == adhuc::DeviceSelection::Kind::Auto)
    sel.kind = adhuc::DeviceSelection::Kind::OpenCl;
  sel.onDeviceError = adhuc::DeviceErrorPolicy::Fail;
  const auto device = adhuc::makeBackend(sel);
  std::cout << "reference: CPU reference (scalar C++)\n"
            << "device:    " << device->description() << "\n"
            << "seed:      " << options.seed << ", random cases: " << options.randomCases << "\n";
  bool ok = true;
  for (const auto& op : adhuc::conformance::run(*device, options)) {
    std::size_t passed = 0, bytes = 0;
    for (const auto& c : op.cases) {
      passed += c.passed;
      bytes += c.bytesCompared;
      if (!c.passed) std::cout << "  FAIL " << c.label << ": " << c.mismatch << "\n";
    }
    std::cout << (op.passed() ? "PASS " : "FAIL ") << op.operation << "  (" << passed << "/"
              << op.cases.size() << " cases, " << bytes << " bytes compared";
    if (op.skipped) std::cout << "; " << op.skipped << " over --max-operations skipped";
    std::cout << ")\n";
    ok = ok && op.passed();
    if (op.cases.empty() && op.skipped) {
      std::cout << "  FAIL " << op.operation << ": no case ran (raise --max-operations)\n";
      ok = false;
    }
  }
  return ok ? 0 : 1;
}

int cmdDataset(const Args& a) {
  if (a.rest.size() != 2 || a.rest[0] != "check") usageError("usage: adhuc dataset check DIR");
  const std::string dir = a.rest[1];
  const adhuc::armi::DatasetSummary s = adhuc::armi::check(dir);
  std::cout << dir << ": ARMI dataset (" << adhuc::armi::kFormat << "), " << s.sequences
            << " sequences, " << s.frames << " frames, " << s.people << " people, "
            << (s.depthOnly ? "depth only" : "color + depth") << "\n";
  std::size_t total = 0;
  std::cout << "instances per activity (train / test / unsplit):\n";
  for (const auto& [activity, splits] : s.instances) {
    const auto& bySplit = splits;  // clang 14 cannot capture a structured binding
    auto count = [&](const char* k) {
      auto it = bySplit.find(k);
      return it == bySplit.end() ? std::size_t{0} : it->second;
    };
    const std::size_t tr = count("train"), te = count("test"), un = count("unsplit");
    total += tr + te + un;
    std::cout << "  " << activity << ": " << tr << " / " << te << " / " << un << "\n";
  }
  std::cout << "  all: " << total << "\n";
  return 0;
}

// "1,3" -> {1, 3}.
std::vector<int> parseSubjects(const std::string& option, const std::string& value) {
  std::vector<int> out;
  for (const std::string& s : adhuc::cli::splitList(value))
    out.push_back(int(parseNumber(option, s, 1, 1000)));
  return out;
}

int cmdImport(const Args& a) {
  const char* usage =
      "usage: adhuc import utd-mhad DEPTH_FOLDER OUT [--train-subjects 1,3,5,7] "
      "[--test-subjects 2,4,6,8]";
  std::vector<std::string> positional;
  adhuc::utd::SubjectSplit subjects;
  for (std::size_t i = 0; i < a.rest.size(); ++i) {
    const std::string& s = a.rest[i];
    if (s == "--train-subjects" || s == "--test-subjects") {
      if (i + 1 >= a.rest.size()) usageError("import: " + s + " needs a list such as 1,3");
      (s == "--train-subjects" ? subjects.train : subjects.test) =
          parseSubjects("import: " + s, a.rest[++i]);
    } else if (s.starts_with("-")) {
      usageError(std::string("import: unknown option ") + s + "\n" + usage);
    } else {
      positional.push_back(s);
    }
  }
  if (positional.size() != 3 || positional[0] != "utd-mhad") usageError(usage);
  // A subject outside 1-8 or in both lists: InvalidArgument, exit 64.
  const auto s = adhuc::utd::importDataset(
      positional[1], positional[2],
      [](std::size_t done, std::size_t total) {
        std::cerr << "\rimporting " << done << "/" << total << std::flush;
        if (done == total) std::cerr << "\n";
      },
      subjects);
  std::cout << positional[2] << ": " << s.sequences << " sequences (" << s.train << " train, "
            << s.test << " test), " << s.frames << " frames, " << s.activities.size()
            << " activities\n";
  return 0;
}

}  // namespace

namespace {

int dispatch(const Args& a) {
  if (a.command == "devices") return cmdDevices(a);
  if (a.command == "conformance") return cmdConformance(a);
  if (a.command == "dataset") return cmdDataset(a);
  if (a.command == "import") return cmdImport(a);
  if (a.command == "sim") return adhuc::cli::cmdSim(a.rest);
  if (a.command == "convert") return adhuc::cli::cmdConvert(a.rest);
  if (a.command == "track") return adhuc::cli::cmdTrack(a.rest);
  if (a.command == "eval-tracking") return adhuc::cli::cmdEvalTracking(a.rest);
  if (a.command == "train-rejector") return adhuc::cli::cmdTrainRejector(a.rest);
  if (a.command == "train-baseline") return adhuc::cli::cmdTrainBaseline(a.rest);
  if (a.command == "features") return adhuc::cli::cmdFeatures(a.rest, selection(a));
  if (a.command == "train") return adhuc::cli::cmdTrain(a.rest, selection(a));
  if (a.command == "eval") return adhuc::cli::cmdEval(a.rest, selection(a));
  if (a.command == "compare") return adhuc::cli::cmdCompare(a.rest, selection(a));
  if (a.command == "paired") return adhuc::cli::cmdPaired(a.rest);
  if (a.command == "run") return adhuc::cli::cmdRun(a.rest, selection(a));
  if (a.command == "demo") return adhuc::cli::cmdDemo(a.rest, selection(a));
  if (a.command == "version") {
    std::cout << "adhuc " << adhuc::kVersionString << " (engine build "
              << adhuc::recognition::engineFingerprint() << ")\n";
    return 0;
  }
  usageError("unknown command '" + a.command + "'");
}

// What a command wrote to standard output must have reached it: a full disk or
// a closed pipe is an error (exit 1), not a silent loss.
int checkedStdout(const std::string& command, int rc) {
  std::cout.flush();
  if (std::cout.good() && std::fflush(stdout) == 0 && !std::ferror(stdout)) return rc;
  const int err = errno;
  std::cerr << "adhuc " << command << ": writing to standard output failed"
            << (err ? std::string(" (") + std::strerror(err) + ")" : std::string()) << "\n";
  return rc == 0 ? 1 : rc;
}

}  // namespace

int main(int argc, char** argv) {
  adhuc::removeStagingOnInterrupt();  // an interrupted writer leaves no staging behind
  adhuc::cli::checkArgumentsAreUtf8(std::vector<std::string>(argv + 1, argv + argc));
  const Args a = parseArgs(argc, argv);
  try {
    const std::size_t positionalOutputs = a.command == "import" || a.command == "convert" ? 1 : 0;
    // With an output on '-', standard output is that output's alone: the
    // command's report lines go to standard error.
    if (adhuc::cli::checkOutputNames(a.command, a.rest, positionalOutputs))
      std::cout.rdbuf(std::cerr.rdbuf());
    adhuc::cli::refuseOutputsOverInputs(a.command, a.rest, positionalOutputs);
    return checkedStdout(a.command, dispatch(a));
  } catch (const adhuc::DeviceNotFound& e) {
    std::cerr << "adhuc " << a.command << ": " << e.what() << "\n";
    return 2;
  } catch (const adhuc::DataError& e) {
    std::cerr << "adhuc " << a.command << ": " << e.what() << "\n";
    return 1;
  } catch (const adhuc::InvalidArgument& e) {
    std::cerr << "adhuc " << a.command << ": " << e.what() << "\n";
    return 64;
  } catch (const std::exception& e) {
    std::cerr << "adhuc " << a.command << ": " << e.what() << "\n";
    return 1;
  }
}
