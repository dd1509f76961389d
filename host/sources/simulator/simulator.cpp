#include "adhuc/sources/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "sources/simulator/body.hpp"
#include "sources/simulator/render.hpp"

namespace adhuc::sim {

namespace {

constexpr Activity kActivities[] = {Activity::Bend, Activity::Clap, Activity::Flap,
                                    Activity::Kick, Activity::Walk, Activity::Wave};
// Cycles per second of each activity at speed 1 (one bend in 2 s, ...).
float baseFrequency(Activity a) {
  switch (a) {
    case Activity::Bend:
      return 0.45f;
    case Activity::Clap:
      return 1.5f;
    case Activity::Flap:
      return 1.0f;
    case Activity::Kick:
      return 0.7f;
    case Activity::Walk:
      return 0.9f;  // strides
    case Activity::Wave:
      return 1.6f;
    case Activity::Stand:
      return 0.2f;
  }
  return 1.0f;
}

struct Action {
  Activity activity = Activity::Stand;
  bool leftSide = false;
  float frequency = 1.0f, amplitude = 1.0f, phase0 = 0.0f;
};

struct Player {
  BodyShape shape;
  V3 home;  // on the floor
  float yaw = 0;
  std::vector<Action> actions;  // one per round
  int leanArm = -1;             // Motion::leanArm
  float leanAbd = 0;
  float walkAway = 0;  // 0: walks both ways; +-1: only toward +-x and back (clear of a contact)
};

struct Round {
  std::int64_t start = 0, end = 0;  // activity frames, inclusive
};

Rgbf randomColor(std::mt19937_64& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

constexpr Contact kContacts[] = {
    Contact::InFrontOfDesk, Contact::BehindDesk,      Contact::BesideDesk,
    Contact::LeaningOnDesk, Contact::InFrontOfScreen, Contact::BehindScreen,
    Contact::BesideScreen,  Contact::BesidePerson,    Contact::BehindPerson};
constexpr std::size_t kContactCount = std::size(kContacts);

bool isPersonContact(Contact c) { return c == Contact::BesidePerson || c == Contact::BehindPerson; }

// How far a standing body reaches from its centre line: the torso's
// half-depth (front and back) and, sideways, the hanging hands.
float torsoRadius(const BodyShape& b) { return 0.085f * b.height * b.build; }
float toesReach(const BodyShape& b) { return std::max(torsoRadius(b), 0.12f * b.height); }
float handReach(const BodyShape& b) { return 0.22f * b.height; }

// A box from x0..x1 (either order), floor to `height`, z0..z1.
Box standing(float x0, float x1, float height, float z0, float z1, Rgbf albedo, int screen = -1) {
  return {{std::min(x0, x1), -height, std::min(z0, z1)},
          {std::max(x0, x1), 0.0f, std::max(z0, z1)},
          albedo,
          screen};
}

// A screen on a stand, its face toward the camera at zFace, 1.0 m wide and
// 0.6 m tall from 0.75 m up (a TV on a stand), centred at x.
void screenOnStand(float x, float zFace, std::vector<Box>& out) {
  const float depth = 0.05f, bottom = 0.75f, zMid = zFace + depth / 2;
  const Rgbf dark{0.05f, 0.05f, 0.06f}, grey{0.3f, 0.3f, 0.32f};
  out.push_back({{x - 0.5f, -(bottom + 0.6f), zFace}, {x + 0.5f, -bottom, zFace + depth}, dark, 3});
  out.push_back(standing(x - 0.03f, x + 0.03f, bottom, zMid - 0.03f, zMid + 0.03f, grey));
  out.push_back(standing(x - 0.2f, x + 0.2f, 0.03f, zMid - 0.15f, zMid + 0.15f, grey));
}

// What the contact case puts beside player `p`, who stands at p.home, on the
// side `side` (+1: +x) of it (docs/simulator.md "Contact cases").
std::vector<Box> contactBoxes(Contact c, const Player& p, float side) {
  const float x = p.home.x, z = p.home.z, H = p.shape.height;
  const float deskH = std::min(0.74f, 0.48f * H), rT = torsoRadius(p.shape);
  const Rgbf wood{0.45f, 0.3f, 0.18f};
  std::vector<Box> out;
  switch (c) {
    case Contact::InFrontOfDesk:  // the desk's front 2 cm behind the player's back
      out.push_back(standing(x - 0.6f, x + 0.6f, deskH, z + rT + 0.02f, z + rT + 0.62f, wood));
      break;
    case Contact::BehindDesk:  // the desk's back 2 cm before the player's toes
      out.push_back(standing(x - 0.6f, x + 0.6f, deskH, z - toesReach(p.shape) - 0.62f,
                             z - toesReach(p.shape) - 0.02f, wood));
      break;
    case Contact::BesideDesk:  // the desk's side at the player's hanging hand
      out.push_back(standing(x + side * handReach(p.shape), x + side * (handReach(p.shape) + 1.2f),
                             deskH, z - 0.3f, z + 0.3f, wood));
      break;
    case Contact::LeaningOnDesk: {
      // The hand of an arm raised 30 degrees sideways reaches 0.33 H out and
      // 0.414 H up (body.cpp's proportions): the desk's top there, 0.12 m of
      // it under the hand.
      const float edge = 0.33f * H - 0.12f;
      out.push_back(standing(x + side * edge, x + side * (edge + 1.2f), 0.414f * H, z - 0.3f,
                             z + 0.3f, wood));
      break;
    }
    case Contact::InFrontOfScreen:
      screenOnStand(x, z + rT + 0.03f, out);
      break;
    case Contact::BehindScreen:
      screenOnStand(x, z - toesReach(p.shape) - 0.15f, out);
      break;
    case Contact::BesideScreen: {
      const float x0 = x + side * (handReach(p.shape) + 0.5f);
      screenOnStand(x0, z - 0.025f, out);
      break;
    }
    default:
      break;
  }
  return out;
}

// Whether (x, z) on the floor is at least `margin` from every box's footprint.
bool clearOf(const std::vector<Box>& boxes, float x, float z, float margin) {
  for (const auto& b : boxes)
    if (x > b.lo.x - margin && x < b.hi.x + margin && z > b.lo.z - margin && z < b.hi.z + margin)
      return false;
  return true;
}

}  // namespace

const std::vector<std::string>& contactNames() {
  static const std::vector<std::string> names = {
      "in-front-of-desk", "behind-desk",   "beside-desk",   "leaning-on-desk", "in-front-of-screen",
      "behind-screen",    "beside-screen", "beside-person", "behind-person"};
  return names;
}

const char* contactName(Contact c) {
  if (c == Contact::None) return "none";
  if (c == Contact::BySeed) return "by-seed";
  for (std::size_t i = 0; i < kContactCount; ++i)
    if (kContacts[i] == c) return contactNames()[i].c_str();
  return "?";
}

Contact contactFromName(const std::string& name) {
  for (std::size_t i = 0; i < kContactCount; ++i)
    if (contactNames()[i] == name) return kContacts[i];
  if (name == "none") return Contact::None;
  if (name == "by-seed") return Contact::BySeed;
  std::string all;
  for (const auto& n : contactNames()) all += (all.empty() ? "" : ", ") + n;
  throw InvalidArgument("simulator: no contact case \"" + name + "\" (" + all + ", none, by-seed)");
}

const std::vector<std::string>& activities() {
  static const std::vector<std::string> names = {"bend", "clap", "flap", "kick", "walk", "wave"};
  return names;
}

SimConfig SimConfig::preset(const std::string& name) {
  SimConfig c;
  if (name == "paper") return c;
  if (name == "easy") {
    c.players = 2;
    c.minDepthM = 2.0, c.maxDepthM = 4.0;
    c.dynamicBackground = c.robotObstacle = c.furniture = c.illuminationChange = false;
    c.cameraPanDeg = 0, c.cameraMoveM = 0;
    c.followProbability = 1.0, c.deviateProbability = 0.0;
    return c;
  }
  if (name == "contact") {
    c.contact = Contact::BySeed;
    return c;
  }
  if (name == "hard") {
    c.players = 3;
    c.minDepthM = 1.5, c.maxDepthM = 5.5;
    c.playerOcclusion = true;
    c.speed = 1.35;
    c.cameraPanDeg = 18, c.cameraMoveM = 0.6;
    c.followProbability = 0.8, c.deviateProbability = 0.12;
    return c;
  }
  throw InvalidArgument("simulator: no preset \"" + name + "\" (easy, paper, hard, contact)");
}

std::vector<std::string> SimConfig::presetNames() { return {"easy", "paper", "hard", "contact"}; }

struct SceneSimulator::Impl {
  SimConfig config;
  std::uint64_t seed;
  CameraIntrinsics camera;
  Room room;
  std::vector<Box> boxes;
  std::vector<Player> players;
  std::vector<Round> rounds;
  std::int64_t frames = 0, cursor = 0;
  float cameraHeight = 1.15f, cameraPitch = 0.1f;
  float robotZ = 1.3f, robotSpan = 1.4f, robotPeriod = 9.0f;
  armi::SequenceLabels labels;
  Image<std::int8_t> objects;  // of the last frame

  Impl(const SimConfig& c, std::uint64_t s) : config(c), seed(s) {
    if (c.players != 0 && (c.players < 1 || c.players > 8))
      throw InvalidArgument("simulator: players must be 1-8 (0: 2-3 by seed)");
    if (c.rounds < 1 || c.rounds > 1000 || !(c.roundSeconds > 0.5) || !(c.restSeconds >= 0))
      throw InvalidArgument("simulator: rounds 1-1000, roundSeconds > 0.5, restSeconds >= 0");
    if (!(c.minDepthM >= 1.0) || !(c.maxDepthM > c.minDepthM) || c.maxDepthM > 6.5)
      throw InvalidArgument("simulator: need 1 <= minDepthM < maxDepthM <= 6.5");
    std::mt19937_64 rng(mix64(s ^ 0xada5eed));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    room.halfWidth = 3.0f + 1.0f * u(rng);
    room.backZ = std::max(c.maxDepthM + 1.2, 6.0) + 1.0f * u(rng);
    room.height = 2.6f + 0.4f * u(rng);
    cameraHeight = 1.05f + 0.2f * u(rng);
    cameraPitch = 0.08f + 0.06f * u(rng);

    // Players: height, build, clothing, place.
    const Contact contact = c.contact == Contact::BySeed
                                ? kContacts[(s + kContactCount - 1) % kContactCount]
                                : c.contact;
    int n = c.players ? c.players : 2 + int(rng() % 2);
    if (isPersonContact(contact)) {
      if (c.players == 1)
        throw InvalidArgument(std::string("simulator: contact case ") + contactName(contact) +
                              " needs two players or more");
      n = std::max(n, 2);
    }
    std::vector<Box> contactObjects;
    float side = 1;  // where the contact is, seen from player 1: +x or -x
    for (int i = 0; i < n; ++i) {
      Player p;
      p.shape.height = 1.0f + 0.9f * u(rng);
      p.shape.build = 0.85f + 0.4f * u(rng);
      p.shape.shirt = randomColor(rng, 0.1f, 0.9f);
      p.shape.pants = randomColor(rng, 0.05f, 0.5f);
      const float tone = 0.35f + 0.55f * u(rng);
      p.shape.skin = {tone, tone * 0.78f, tone * 0.62f};
      p.shape.hair = randomColor(rng, 0.02f, 0.35f);
      p.shape.shoes = randomColor(rng, 0.05f, 0.3f);
      p.yaw = (u(rng) - 0.5f) * 0.6f;
      if (contact != Contact::None && i == 0) {
        side = placeInContact(p, contact, rng);
        contactObjects = contactBoxes(contact, p, side);
        players.push_back(p);
        continue;
      }
      if (isPersonContact(contact) && i == 1) {
        placeTouching(p, players[0], contact, side, rng);
        players.push_back(p);
        continue;
      }
      // Depth, then a lateral place in view and clear of the others (or,
      // with playerOcclusion, partly behind one of them) and of a contact case's objects.
      for (int attempt = 0; attempt < 200; ++attempt) {
        const float z = float(c.minDepthM + (c.maxDepthM - c.minDepthM) * u(rng));
        const float half = 0.52f * z - 0.35f;  // stay in the 640-px-wide view
        const float x = (2 * u(rng) - 1) * std::max(0.1f, half);
        bool ok = true;
        for (const auto& o : players) {
          const float dx = std::abs(o.home.x - x), dz = std::abs(o.home.z - z);
          const bool apart = dx > 0.75f;
          const bool behind = c.playerOcclusion && dz > 1.0f && dx > 0.25f;
          ok = ok && (apart || behind);
        }
        ok = ok && clearOf(contactObjects, x, z, 0.4f);
        if (ok || attempt == 199) {
          p.home = {x, 0, z};
          break;
        }
      }
      players.push_back(p);
    }

    // Rounds of Simon says: a command, and what each player does.
    const std::int64_t rest = std::int64_t(std::lround(c.restSeconds * camera.fps));
    const std::int64_t len = std::int64_t(std::lround(c.roundSeconds * camera.fps));
    std::int64_t t = rest;
    // Simon's commands: each block of six rounds calls every activity once,
    // in a shuffled order, so scenes are balanced across activities.
    std::vector<Activity> commands;
    while (int(commands.size()) < c.rounds) {
      std::vector<Activity> block(std::begin(kActivities), std::end(kActivities));
      std::shuffle(block.begin(), block.end(), rng);
      commands.insert(commands.end(), block.begin(), block.end());
    }
    for (int r = 0; r < c.rounds; ++r) {
      const std::int64_t jitter = std::int64_t(rng() % std::uint64_t(camera.fps / 2 + 1));
      rounds.push_back({t, t + len + jitter - 1});
      t += len + jitter + rest;
      const Activity command = commands[std::size_t(r)];
      for (auto& p : players) {
        Action a;
        const float roll = u(rng);
        if (roll < c.followProbability)
          a.activity = command;
        else if (roll < c.followProbability + c.deviateProbability)
          a.activity = kActivities[rng() % 6];
        else
          a.activity = Activity::Stand;  // fails to follow: no instance
        a.leftSide = rng() % 2;
        a.frequency = baseFrequency(a.activity) * float(c.speed) * (0.75f + 0.55f * u(rng));
        a.amplitude = 0.6f + 0.4f * u(rng);
        a.phase0 = u(rng);
        p.actions.push_back(a);
      }
    }
    frames = t;

    for (std::size_t i = 0; i < players.size(); ++i) {
      armi::PersonSegments ps;
      ps.id = int(i) + 1;
      for (std::size_t r = 0; r < rounds.size(); ++r)
        if (players[i].actions[r].activity != Activity::Stand)
          ps.segments.push_back(
              {activityName(players[i].actions[r].activity), rounds[r].start, rounds[r].end});
      labels.people.push_back(ps);
    }

    // The room's furniture and screens.
    const float W = room.halfWidth, Z = room.backZ;
    if (c.dynamicBackground) {
      boxes.push_back(
          {{-0.75f, -1.95f, Z - 0.07f}, {0.75f, -1.1f, Z}, {0.05f, 0.05f, 0.06f}, 0});  // TV
    }
    if (c.furniture) {
      boxes.push_back(
          {{-W, -0.74f, Z - 3.0f}, {-W + 0.75f, 0.0f, Z - 1.4f}, {0.45f, 0.3f, 0.18f}});  // desk
      boxes.push_back(
          {{W - 0.45f, -1.9f, Z - 2.6f}, {W, 0.0f, Z - 1.6f}, {0.5f, 0.42f, 0.3f}});  // shelf
      // A low box between the camera and one player: partial occlusion (not
      // in a contact case, whose own object is the point).
      if (contact == Contact::None) {
        const Player& p = players[rng() % players.size()];
        const float bz = std::max(1.0f, p.home.z - 0.9f);
        boxes.push_back({{p.home.x - 0.35f, -0.55f, bz},
                         {p.home.x + 0.35f, 0.0f, bz + 0.4f},
                         {0.3f, 0.45f, 0.6f}});
      }
    }
    if (c.dynamicBackground) {
      for (int m = 0; m < 2; ++m) {
        const float z0 = Z - 2.7f + 0.75f * m;
        boxes.push_back({{-W + 0.1f, -1.12f, z0},
                         {-W + 0.6f, -0.78f, z0 + 0.06f},
                         {0.05f, 0.05f, 0.05f},
                         1 + m});
      }
    }
    boxes.insert(boxes.end(), contactObjects.begin(), contactObjects.end());
    robotZ = float(1.1 + 0.4 * u(rng));
    robotPeriod = 7.0f + 4.0f * u(rng);
  }

  // A contact case's player: 2.0-4.5 m away (within the preset's depths),
  // facing the camera within +-5 degrees, off the view's centre by up to
  // its half-width less 0.65 m; the contact goes on the side toward the
  // centre (returned: +1 for +x). Beside something, the player walks away
  // from it and back; leaning on a desk, rests that side's hand on it.
  float placeInContact(Player& p, Contact contact, std::mt19937_64& rng) const {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float front = contact == Contact::BehindPerson ? 0.45f : 0.0f;
    const float zlo = std::max(float(config.minDepthM) + front, 2.0f);
    const float zhi = std::max(zlo + 0.1f, std::min(float(config.maxDepthM), 4.5f));
    const float z = zlo + (zhi - zlo) * u(rng);
    const float x = (2 * u(rng) - 1) * std::max(0.1f, 0.52f * z - 0.65f);
    p.home = {x, 0, z};
    p.yaw *= 0.3f;
    const float side = x > 0 ? -1.0f : 1.0f;
    if (contact == Contact::BesideDesk || contact == Contact::LeaningOnDesk ||
        contact == Contact::BesideScreen || isPersonContact(contact))
      p.walkAway = -side;
    if (contact == Contact::LeaningOnDesk) {
      p.leanArm = side > 0 ? 1 : 0;  // the person's left is the world's +x (facing the camera)
      p.leanAbd = 30.0f * kPi / 180.0f;
    }
    return side;
  }

  // The second player of a person contact case: shoulder to shoulder with
  // the first (hanging hands touching, within 0.1 m in depth), or 0.45 m in
  // front of the first and 0.25 m to the side, hiding part of them.
  void placeTouching(Player& q, const Player& first, Contact contact, float side,
                     std::mt19937_64& rng) const {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    q.yaw *= 0.3f;
    q.walkAway = side;
    if (contact == Contact::BesidePerson)
      q.home = {first.home.x + side * (handReach(first.shape) + handReach(q.shape)), 0,
                first.home.z + 0.1f * (2 * u(rng) - 1)};
    else
      q.home = {first.home.x + side * 0.25f, 0, first.home.z - 0.45f};
  }

  SceneFrame sceneAt(std::int64_t f) const {
    SceneFrame s;
    s.frame = f;
    s.room = room;
    s.boxes = boxes;
    const float t = float(f) / float(camera.fps);
    const float pan = float(config.cameraPanDeg) * kPi / 180.0f * std::sin(2 * kPi * t / 11.0f);
    const float move = float(config.cameraMoveM) * std::sin(2 * kPi * t / 17.0f + 1.0f);
    s.camera = yawPitch(pan, cameraPitch, {0.0f, -cameraHeight, move});
    s.illumination = 1.0f;
    if (config.illuminationChange)
      s.illumination = 1.0f + 0.18f * std::sin(2 * kPi * t / 13.0f) -
                       (std::fmod(t, 20.0f) > 14.0f ? 0.25f : 0.0f);
    for (std::size_t i = 0; i < players.size(); ++i) {
      const Player& p = players[i];
      Motion m;
      m.leanArm = p.leanArm;
      m.leanAbd = p.leanAbd;
      V3 root = p.home;
      float yaw = p.yaw;
      for (std::size_t r = 0; r < rounds.size(); ++r) {
        const Round& rd = rounds[r];
        const Action& a = p.actions[r];
        if (f < rd.start - 10 || f > rd.end + 10) continue;
        const float local = float(f - rd.start) / float(camera.fps);
        const float dur = float(rd.end - rd.start + 1) / float(camera.fps);
        m.activity = a.activity;
        m.leftSide = a.leftSide;
        m.amplitude = a.amplitude;
        m.phase = a.phase0 + a.frequency * local;
        // Ease in and out over 0.3 s at the segment's ends.
        m.envelope =
            smoothstep(-0.05f, 0.3f, local) * (1 - smoothstep(dur - 0.3f, dur + 0.05f, local));
        if (a.activity == Activity::Walk) {
          // Walk sideways and back, facing the way of travel.
          const float span = 0.5f * a.amplitude;
          const float w = 2 * kPi * local / std::max(dur, 1.0f);
          const float sw = std::sin(w);
          // One-sided (walkAway): out to one side and back, clear of a contact.
          root.x += (p.walkAway != 0 ? p.walkAway * std::abs(sw) : sw) * span * m.envelope;
          const float velocity =
              p.walkAway != 0 ? p.walkAway * (sw >= 0 ? 1 : -1) * std::cos(w) : std::cos(w);
          const float dir = velocity >= 0 ? 1.0f : -1.0f;
          yaw = p.yaw + m.envelope * dir * kPi / 2;
          m.phase = a.phase0 + 2.0f * span * std::abs(std::sin(w)) + a.frequency * local;
        }
        break;
      }
      if (m.activity == Activity::Stand) m.phase = 0.2f * t + float(i);
      const std::size_t before = s.capsules.size();
      poseBody(p.shape, root, yaw, m, s.capsules);
      s.owner.insert(s.owner.end(), s.capsules.size() - before, int(i));
    }
    if (config.robotObstacle) {
      const float t2 = 2 * kPi * t / robotPeriod;
      const V3 root{robotSpan * std::sin(t2), 0, robotZ};
      const std::size_t before = s.capsules.size();
      poseRobot(root, std::cos(t2) >= 0 ? -kPi / 2 : kPi / 2, t * 1.6f, s.capsules);
      s.owner.insert(s.owner.end(), s.capsules.size() - before, int(kRobot));
    }
    return s;
  }
};

SceneSimulator::SceneSimulator(const SimConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, seed)) {}
SceneSimulator::~SceneSimulator() = default;

std::string SceneSimulator::name() const { return "simulator seed " + std::to_string(impl_->seed); }
const CameraIntrinsics& SceneSimulator::camera() const { return impl_->camera; }
std::int64_t SceneSimulator::frameCount() const { return impl_->frames; }
const armi::SequenceLabels& SceneSimulator::segments() const { return impl_->labels; }
const Image<std::int8_t>& SceneSimulator::objectLabels() const { return impl_->objects; }

const char* objectLabelName(int label) {
  switch (label) {
    case kRoom:
      return "room";
    case kRobot:
      return "robot";
    case kScreen:
      return "screen";
    case kFurniture:
      return "furniture";
    default:
      return label >= 0 ? "person" : "?";
  }
}

std::optional<RgbdFrame> SceneSimulator::read() {
  Impl& s = *impl_;
  if (s.cursor >= s.frames) return std::nullopt;
  const std::int64_t f = s.cursor++;
  RgbdFrame out;
  out.index = f;
  out.timestampS = double(f) / s.camera.fps;
  out.camera = s.camera;
  std::vector<PersonPixels> people;
  SensorModel sensor;
  sensor.noise = s.config.sensorNoise;
  render(s.sceneAt(f), s.camera, sensor, s.seed, out, people, &s.objects);
  std::vector<PersonTruth> truth;
  for (std::size_t i = 0; i < s.players.size(); ++i) {
    const PersonPixels& q = people[i];
    if (q.visible == 0) continue;  // not in view
    PersonTruth t;
    t.id = int(i) + 1;
    t.box = {q.x0, q.y0, q.x1 - q.x0 + 1, q.y1 - q.y0 + 1};
    const double n = double(q.visible);
    t.center = {q.sx / n, q.sy / n, q.sz / n};
    t.visible = q.covered ? double(q.visible) / double(q.covered) : 0.0;
    truth.push_back(t);
  }
  out.truth = std::move(truth);
  return out;
}

std::vector<std::uint64_t> benchmarkSeeds() {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 1; s <= 40; ++s) seeds.push_back(1000 + s);
  return seeds;
}

std::vector<std::uint64_t> largeBenchmarkSeeds() {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 1; s <= 120; ++s) seeds.push_back(1000 + s);
  return seeds;
}

void writeDataset(const SimConfig& config, const std::vector<std::uint64_t>& seeds, bool split,
                  const std::filesystem::path& out,
                  const std::function<void(std::int64_t, std::int64_t)>& onFrame) {
  if (seeds.empty()) throw InvalidArgument("simulator: no seeds");
  std::int64_t total = 0, done = 0;
  for (auto s : seeds) total += SceneSimulator(config, s).frameCount();
  armi::DatasetWriter writer(out, activities());
  writer.setPngCompression(1);  // sensor noise makes color nearly incompressible: favour speed
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    SceneSimulator sim(config, seeds[i]);
    const std::string id = "sim" + std::to_string(seeds[i]);
    std::optional<armi::Split> sp;
    if (split) sp = i % 2 == 0 ? armi::Split::Train : armi::Split::Test;
    writer.beginSequence(id, sp, sim.camera());
    armi::SequenceLabels labels = sim.segments();
    while (auto f = sim.next()) {
      writer.writeFrame(*f);
      labels.frames[f->index] = *f->truth;
      if (onFrame) onFrame(++done, total);
    }
    writer.endSequence(labels);
  }
  writer.commit();
}

}  // namespace adhuc::sim
