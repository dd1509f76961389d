#pragma once
// Procedurally rendered Simon Says scenes: 2-3 articulated players in a room
// with a TV, monitors, furniture and a small walking robot, seen by a moving
// Kinect-like sensor, with ground truth per frame. Deterministic for a seed.
// docs/simulator.md describes the models and their sources.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::sim {

// The six activities of the paper's Simon Says games, in class order.
const std::vector<std::string>& activities();

// Staged contact (docs/simulator.md "Contact cases"): the first player placed
// touching something on purpose, so that segmentation is tested against it.
// The name says where the player is: "in-front-of-desk" has the desk right
// behind the player, "behind-screen" a standing screen between the camera
// and the player, "beside-person" a second player shoulder to shoulder.
enum class Contact {
  None,
  InFrontOfDesk,
  BehindDesk,
  BesideDesk,
  LeaningOnDesk,  // beside a desk, one hand resting on its top
  InFrontOfScreen,
  BehindScreen,
  BesideScreen,
  BesidePerson,
  BehindPerson,  // a second player 0.45 m in front, offset 0.25 m sideways
  BySeed,        // one of the above, by the scene's seed (the "contact" preset)
};
// The cases' names in enum order, without None and BySeed.
const std::vector<std::string>& contactNames();
Contact contactFromName(const std::string& name);  // InvalidArgument if unknown
const char* contactName(Contact c);                // "none", "by-seed" or a case's name

struct SimConfig {
  int players = 0;            // 2 or 3; 0: chosen by the seed (2-3)
  int rounds = 6;             // "Simon says ..." rounds per scene
  double roundSeconds = 3.5;  // length of one round's activity
  double restSeconds = 1.0;   // standing between rounds
  double minDepthM = 1.5;     // players stand between these depths
  double maxDepthM = 5.0;
  double speed = 1.0;                // scales every motion's frequency
  double followProbability = 0.88;   // a player does what Simon says
  double deviateProbability = 0.07;  // ... else another activity; else stands still
  // Each part of what makes the problem hard, switchable:
  bool dynamicBackground = true;  // TV and monitors showing changing images
  bool robotObstacle = true;      // small human-shaped robot walking in front
  bool furniture = true;          // desks, shelf, and an occluding box
  bool playerOcclusion = false;   // players placed partly behind one another
  bool illuminationChange = true;
  double cameraPanDeg = 8.0;  // amplitude of the robot head's pan
  double cameraMoveM = 0.3;   // amplitude of the base's forward/backward move
  bool sensorNoise = true;    // Kinect depth noise, quantization, dropouts; color noise
  Contact contact = Contact::None;

  // "easy": 2 players, static camera, no clutter; "paper": the paper's
  // setting; "hard": 3 players, occlusion, faster motion, more camera motion;
  // "contact": the paper's setting with a contact case chosen by the seed.
  static SimConfig preset(const std::string& name);
  static std::vector<std::string> presetNames();
};

// What a simulated pixel shows: a person's index (0, 1, ...; ground-truth id
// minus 1) or one of these.
enum ObjectLabel : std::int8_t {
  kRoom = -1,       // floor, walls, ceiling
  kRobot = -2,      // the small walking robot
  kScreen = -3,     // the TV and the monitors
  kFurniture = -4,  // desks, shelf, the occluding box
};
const char* objectLabelName(int label);  // "person", "room", "robot", "screen", "furniture"

// One scene as a FrameSource: frames are rendered on demand.
class SceneSimulator final : public FrameSource {
 public:
  SceneSimulator(const SimConfig& config, std::uint64_t seed);
  ~SceneSimulator() override;
  std::string name() const override;
  const CameraIntrinsics& camera() const override;

 protected:
  std::optional<RgbdFrame> read() override;

 public:
  std::int64_t frameCount() const;
  // The activity segments of the whole scene (ARMI labels without frames).
  const armi::SequenceLabels& segments() const;
  // What each pixel of the last frame from next() shows (ObjectLabel); for
  // scoring false detections by what they are.
  const Image<std::int8_t>& objectLabels() const;
  const armi::SequenceLabels* activityLabels() const override { return &segments(); }
  const Image<std::int8_t>* pixelObjectLabels() const override { return &objectLabels(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The project's standard ARMI benchmark: the "paper" preset over these seeds,
// even positions train, odd positions test (docs/benchmark.md).
std::vector<std::uint64_t> benchmarkSeeds();
// The large benchmark (`sim:benchmark-large`): the same preset over three
// times the scenes, the benchmark's 40 first, so that a 3-point difference
// between two rows of Table I is significant (docs/benchmark.md, "Sizing").
std::vector<std::uint64_t> largeBenchmarkSeeds();

// Writes scenes as one ARMI dataset (atomically); split: alternate train/test
// when `split` is true, else none. onFrame(done, total) reports progress.
void writeDataset(const SimConfig& config, const std::vector<std::uint64_t>& seeds, bool split,
                  const std::filesystem::path& out,
                  const std::function<void(std::int64_t, std::int64_t)>& onFrame = {});

}  // namespace adhuc::sim
