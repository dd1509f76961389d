#pragma once
// The engine side of adhuc_node: ROS messages (as host/ros1/ros_messages.hpp's
// plain structs) in, each person's state and activity out, through the
// library's Pipeline. C++17 and std only: node_main.cpp, which includes ROS,
// is C++17 (ros_messages.hpp says why); node_engine.cpp is C++20.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ros1/ros_messages.hpp"

namespace adhuc::node {

struct EngineConfig {
  std::string modelPath;        // an activity model file (adhuc train)
  std::string device = "auto";  // cpu, opencl, opencl:N, auto (as adhuc --device)
  int threads = 1;              // PipelineParameters::threads: 1 or 2
  int windowFrames = 90;        // PipelineParameters::windowFrames
  bool forgetUnseen = true;     // PipelineParameters::forgetUnseen (a live stream)
  bool annotatedImage = true;   // draw FrameOut::annotated
  bool warmUp = true;           // Pipeline::warmUp at start: no first-frame stall
};

struct PersonOut {
  int id = 0;
  std::string state;  // tentative, confirmed, lost
  bool inView = false;
  int box[4] = {0, 0, 0, 0};  // x, y, width, height
  double center[3] = {0, 0, 0};
  std::string activity;
  std::vector<double> scores;
  int windowFeatures = 0;
  double windowFill = 0;
};

struct FrameOut {
  std::int64_t frame = 0;
  rosio::Stamp stamp;
  std::string frameId;
  std::vector<PersonOut> people;
  double processMs = 0;
  std::optional<rosio::ImageMsg> annotated;  // bgr8
};

// A frame the engine refuses (what() names the topic and field); the node
// logs it, counts it and goes on.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Engine {
 public:
  // std::runtime_error naming the parameter for a model or device that
  // cannot be used.
  explicit Engine(const EngineConfig& config);
  ~Engine();
  std::string describe() const;
  const std::vector<std::string>& activities() const;
  // One synchronised frame; `index` rises with every depth image received
  // (dropped ones too). With threads = 2 the result is the frame before's
  // (nothing for the first); flush() gives the last.
  std::optional<FrameOut> push(std::int64_t index, const rosio::ImageMsg& depth,
                               const rosio::ImageMsg* color, const rosio::CameraInfoMsg& info);
  std::optional<FrameOut> flush();
  // Frames pushed whose result has not come out yet (0 or 1; 0 after a
  // frame the pipeline refused, which starts it again).
  std::size_t framesInFlight() const;
  // What the start's Pipeline::warmUp took (0 frames without it).
  int warmUpFrames() const;
  double warmUpMs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adhuc::node
