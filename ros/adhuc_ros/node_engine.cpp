// The engine side of adhuc_node: node_engine.hpp.
#include "node_engine.hpp"

#include <chrono>
#include <deque>

#include "adhuc/adhuc.hpp"
#include "sources/ros_images.hpp"
#include "tools/adhuc/pipeline.hpp"

namespace adhuc::node {

struct Engine::Impl {
  EngineConfig config;
  recognition::ActivityModel model;
  std::unique_ptr<Backend> backend;
  std::optional<Pipeline> pipeline;
  std::optional<CameraIntrinsics> camera;
  std::optional<std::int64_t> firstNs;
  std::int64_t lastNs = 0;
  PipelineParameters parameters;
  struct InFlight {
    rosio::Stamp stamp;
    std::string frameId;
    std::chrono::steady_clock::time_point started;
  };
  std::deque<InFlight> inFlight;
  int warmUpFrames = 0;
  double warmUpMs = 0;

  explicit Impl(const EngineConfig& c) : config(c), model(loadModel(c.modelPath)) {
    if (c.threads != 1 && c.threads != 2)
      throw std::runtime_error("~threads: 1 or 2, got " + std::to_string(c.threads));
    if (c.windowFrames < 1 || c.windowFrames > 100000)
      throw std::runtime_error("~window_frames: 1 to 100000, got " + std::to_string(c.windowFrames));
    try {
      auto selection = DeviceSelection::fromEnvironment();
      const auto policy = selection.onDeviceError;
      selection = DeviceSelection::parse(c.device);
      selection.onDeviceError = policy;
      backend = makeBackend(selection);
    } catch (const std::exception& e) {
      throw std::runtime_error("~device '" + c.device + "': " + e.what());
    }
    parameters.windowFrames = c.windowFrames;
    parameters.threads = c.threads;
    parameters.forgetUnseen = c.forgetUnseen;
    pipeline.emplace(model, *backend, parameters);
    if (c.warmUp) {
      const auto t0 = std::chrono::steady_clock::now();
      warmUpFrames = pipeline->warmUp();
      warmUpMs =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
  }

  static recognition::ActivityModel loadModel(const std::string& path) {
    try {
      return recognition::ActivityModel::load(path);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("~model: ") + e.what());
    }
  }

  RgbdFrame frameOf(std::int64_t index, const rosio::ImageMsg& depth, const rosio::ImageMsg* color,
                    const rosio::CameraInfoMsg& info) {
    try {
      CameraIntrinsics cam = rosio::intrinsicsOf(info, "camera_info");
      cam.validate("camera_info");
      if (camera && (cam.width != camera->width || cam.height != camera->height))
        throw InputError("camera_info: " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                         ", the first frame's was " + std::to_string(camera->width) + "x" +
                         std::to_string(camera->height));
      if (!camera) camera = cam;
      if (!rosio::isDepthEncoding(depth.encoding))
        throw InputError("depth: encoding '" + depth.encoding + "' is not depth (16UC1, mono16, 32FC1)");
      RgbdFrame f;
      f.index = index;
      const std::int64_t ns = depth.stamp.ns();
      if (!firstNs) firstNs = ns;
      f.timestampS = double(ns - *firstNs) * 1e-9;
      f.camera = cam;
      if (depth.width != std::uint32_t(cam.width) || depth.height != std::uint32_t(cam.height))
        throw InputError("depth: " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         ", camera_info says " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
      f.depthM = rosio::depthFromImage(depth, "depth");
      if (color) {
        if (!rosio::isColorEncoding(color->encoding))
          throw InputError("color: encoding '" + color->encoding + "' is not rgb8, bgr8, rgba8 or bgra8");
        if (color->width != std::uint32_t(cam.width) || color->height != std::uint32_t(cam.height))
          throw InputError("color: " + std::to_string(color->width) + "x" + std::to_string(color->height) +
                           ", depth is " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                           " (color must be registered to depth)");
        f.color = rosio::colorFromImage(*color, "color");
      }
      if (ns < lastNs) throw InputError("depth: stamp before the previous frame's");
      return f;
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {  // DataError, InvalidArgument from the decoders
      throw InputError(e.what());
    }
  }

  FrameOut out(const FrameResult& r) {
    InFlight in = inFlight.front();
    inFlight.pop_front();
    FrameOut o;
    o.frame = r.frame;
    o.stamp = in.stamp;
    o.frameId = in.frameId;
    o.processMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - in.started).count();
    for (const auto& p : r.people) {
      PersonOut q;
      q.id = p.id;
      q.state = trackStateName(p.state);
      q.inView = p.region >= 0;
      if (q.inView) {
        const auto& reg = r.regions[std::size_t(p.region)];
        q.box[0] = reg.box.x, q.box[1] = reg.box.y, q.box[2] = reg.box.width, q.box[3] = reg.box.height;
        q.center[0] = reg.centroid[0], q.center[1] = reg.centroid[1], q.center[2] = reg.centroid[2];
      } else {
        q.center[0] = p.position[0], q.center[1] = p.position[1], q.center[2] = p.position[2];
      }
      if (p.activity) {
        q.activity = p.activity->label;
        q.scores = p.activity->scores;
        q.windowFeatures = p.activity->windowFeatures;
        q.windowFill = p.activity->windowFill;
      }
      o.people.push_back(std::move(q));
    }
    if (config.annotatedImage && r.input) {
      const cv::Mat img = cli::annotated(*r.input, r);
      rosio::ImageMsg m;
      m.stamp = o.stamp;
      m.frameId = o.frameId;
      m.width = std::uint32_t(img.cols), m.height = std::uint32_t(img.rows);
      m.encoding = "bgr8";
      m.step = m.width * 3;
      m.data.assign(img.data, img.data + std::size_t(m.step) * m.height);
      o.annotated = std::move(m);
    }
    return o;
  }
};

Engine::Engine(const EngineConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Engine::~Engine() = default;
std::string Engine::describe() const {
  return impl_->pipeline->describe() + "; " + impl_->backend->description() + "; model " + impl_->model.name;
}
const std::vector<std::string>& Engine::activities() const { return impl_->pipeline->activities(); }

std::optional<FrameOut> Engine::push(std::int64_t index, const rosio::ImageMsg& depth,
                                     const rosio::ImageMsg* color, const rosio::CameraInfoMsg& info) {
  RgbdFrame f = impl_->frameOf(index, depth, color, info);
  impl_->lastNs = depth.stamp.ns();
  impl_->inFlight.push_back({depth.stamp, depth.frameId, std::chrono::steady_clock::now()});
  std::optional<FrameResult> r;
  try {
    r = impl_->pipeline->push(std::move(f));
  } catch (const std::exception& e) {
    // A frame the pipeline refuses, or a device error, leaves it unusable
    // (pipeline.hpp): a new one starts with the next frame, its tracks
    // forgotten.
    impl_->inFlight.clear();
    impl_->pipeline.emplace(impl_->model, *impl_->backend, impl_->parameters);
    throw InputError(std::string(e.what()) + " (the tracks start again)");
  }
  if (!r) return std::nullopt;
  return impl_->out(*r);
}

std::size_t Engine::framesInFlight() const { return impl_->inFlight.size(); }
int Engine::warmUpFrames() const { return impl_->warmUpFrames; }
double Engine::warmUpMs() const { return impl_->warmUpMs; }

std::optional<FrameOut> Engine::flush() {
  auto r = impl_->pipeline->flush();
  if (!r) return std::nullopt;
  return impl_->out(*r);
}

}  // namespace adhuc::node
