// Body proportions after Drillis and Contini (segment lengths as fractions of
// stature, as tabulated in Winter, "Biomechanics and Motor Control of Human
// Movement", 4th ed., fig. 4.1).
#include "sources/simulator/body.hpp"

#include <cmath>

namespace adhuc::sim {

namespace {

float rad(float deg) { return deg * kPi / 180.0f; }

// A limb direction in the body frame (x: the person's right, y: up, z: the
// person's forward) from two angles: raise forward (flexion) and raise
// sideways (abduction, positive away from the body on that side).
V3 limbDir(float flexion, float abduction, float side) {
  // Start pointing down (-y); abduct in the frontal plane, then flex forward.
  const float sa = std::sin(abduction), ca = std::cos(abduction);
  V3 d{side * sa, -ca, 0.0f};
  const float sf = std::sin(flexion), cf = std::cos(flexion);
  return {d.x, d.y * cf, -d.y * sf};
}

struct Angles {
  float torsoPitch = 0;  // bend forward
  // per side: [0] right, [1] left
  float armFlex[2] = {rad(5), rad(5)}, armAbd[2] = {rad(8), rad(8)};
  float foreFlex[2] = {rad(15), rad(15)}, foreAbd[2] = {rad(5), rad(5)};
  float thighFlex[2] = {0, 0}, thighAbd[2] = {rad(3), rad(3)};
  float kneeBend[2] = {0, 0};
};

Angles lerp(const Angles& a, const Angles& b, float w) {
  auto mix = [w](float x, float y) { return x + (y - x) * w; };
  Angles r;
  r.torsoPitch = mix(a.torsoPitch, b.torsoPitch);
  for (int s = 0; s < 2; ++s) {
    r.armFlex[s] = mix(a.armFlex[s], b.armFlex[s]);
    r.armAbd[s] = mix(a.armAbd[s], b.armAbd[s]);
    r.foreFlex[s] = mix(a.foreFlex[s], b.foreFlex[s]);
    r.foreAbd[s] = mix(a.foreAbd[s], b.foreAbd[s]);
    r.thighFlex[s] = mix(a.thighFlex[s], b.thighFlex[s]);
    r.thighAbd[s] = mix(a.thighAbd[s], b.thighAbd[s]);
    r.kneeBend[s] = mix(a.kneeBend[s], b.kneeBend[s]);
  }
  return r;
}

// Joint angles of each activity at phase p (cycles) and amplitude a.
Angles activityAngles(const Motion& m) {
  Angles g;
  const float p = 2 * kPi * m.phase, a = m.amplitude;
  const int s = m.leftSide ? 1 : 0, o = 1 - s;
  const float c = 0.5f - 0.5f * std::cos(p);  // 0 -> 1 -> 0 each cycle
  switch (m.activity) {
    case Activity::Stand:
      g.torsoPitch = rad(1.5f) * std::sin(p);
      break;
    case Activity::Bend:
      g.torsoPitch = rad(25 + 45 * a) * c;
      for (int k = 0; k < 2; ++k) g.armFlex[k] = g.foreFlex[k] = g.torsoPitch * 0.9f;
      break;
    case Activity::Clap:
      for (int k = 0; k < 2; ++k) {
        g.armFlex[k] = rad(55 + 20 * a);
        g.armAbd[k] = rad(5 + 35 * a) * (1 - c);  // hands apart -> together
        g.foreFlex[k] = rad(80);
        g.foreAbd[k] = rad(-25 + 35 * a * (1 - c));
      }
      break;
    case Activity::Flap:
      for (int k = 0; k < 2; ++k) {
        g.armAbd[k] = rad(10 + 80 * a * c);
        g.foreAbd[k] = g.armAbd[k] + rad(5);
        g.armFlex[k] = g.foreFlex[k] = rad(5);
      }
      break;
    case Activity::Kick:
      g.thighFlex[s] = rad(20 + 50 * a) * c;
      g.kneeBend[s] = g.thighFlex[s] * (1 - c) * 1.2f;  // extended at the top of the kick
      g.armAbd[0] = g.armAbd[1] = rad(15);
      break;
    case Activity::Walk: {
      const float w = std::sin(p);
      for (int k = 0; k < 2; ++k) {
        const float sgn = k == 0 ? 1.0f : -1.0f;
        g.thighFlex[k] = rad(22 * a) * w * sgn;
        g.kneeBend[k] = rad(35) * std::max(0.0f, w * sgn) * a;  // the swinging leg's knee
        g.armFlex[k] = -rad(18 * a) * w * sgn;
        g.foreFlex[k] = g.armFlex[k] + rad(20);
      }
      break;
    }
    case Activity::Wave:
      g.armAbd[s] = rad(115 + 25 * a);
      g.armFlex[s] = rad(15);
      g.foreAbd[s] = rad(165) + rad(20 + 15 * a) * std::sin(p);
      g.foreFlex[s] = rad(20);
      (void)o;
      break;
  }
  return g;
}

V3 toWorld(V3 root, float yaw, V3 b) {
  // body frame: x the person's right, y up, z the person's forward. Facing
  // yaw = 0 means looking at the camera (world -z); the person's right is
  // then world -x. World y is down.
  const float cy = std::cos(yaw), sy = std::sin(yaw);
  const V3 fwd{-sy, 0, -cy}, right{-cy, 0, sy};
  return root + right * b.x + V3{0, -1, 0} * b.y + fwd * b.z;
}

}  // namespace

const char* activityName(Activity a) {
  switch (a) {
    case Activity::Stand:
      return "stand";
    case Activity::Bend:
      return "bend";
    case Activity::Clap:
      return "clap";
    case Activity::Flap:
      return "flap";
    case Activity::Kick:
      return "kick";
    case Activity::Walk:
      return "walk";
    case Activity::Wave:
      return "wave";
  }
  return "stand";
}

void poseBody(const BodyShape& sh, V3 root, float yaw, const Motion& m, std::vector<Capsule>& out) {
  const float H = sh.height, B = sh.build;
  Motion idle = m;
  idle.activity = Activity::Stand;
  Angles rest = activityAngles(idle), act = activityAngles(m);
  if (m.leanArm == 0 || m.leanArm == 1) {
    const int k = m.leanArm;
    for (Angles* a : {&rest, &act}) {
      if (a == &act && m.activity != Activity::Stand && m.activity != Activity::Kick) continue;
      a->armAbd[k] = a->foreAbd[k] = m.leanAbd;
      a->armFlex[k] = a->foreFlex[k] = rad(5);
    }
  }
  const Angles g = lerp(rest, act, m.envelope);

  const float hipH = 0.530f * H - 0.04f * H * std::max(0.0f, std::sin(g.torsoPitch));
  const V3 pelvis{0, hipH, 0.0f};
  const V3 torsoDir{0, std::cos(g.torsoPitch), std::sin(g.torsoPitch)};
  const float torsoLen = (0.818f - 0.530f) * H;
  const V3 neck = pelvis + torsoDir * torsoLen;
  const V3 side{1, 0, 0};
  const V3 headC = neck + torsoDir * (0.11f * H);
  const float shoulderHalf = 0.129f * H, hipHalf = 0.095f * H;
  const V3 sh0 = neck - torsoDir * (0.03f * H);

  std::vector<Capsule> local;
  auto cap = [&](V3 a, V3 b, float r, Rgbf c) { local.push_back({a, b, r, c}); };
  cap(pelvis + torsoDir * (0.05f * H), neck - torsoDir * (0.05f * H), 0.085f * H * B,
      sh.shirt);                                                                        // torso
  cap(pelvis - side * hipHalf, pelvis + side * hipHalf, 0.055f * H * B, sh.pants);      // pelvis
  cap(sh0 - side * shoulderHalf, sh0 + side * shoulderHalf, 0.045f * H * B, sh.shirt);  // shoulders
  cap(neck, neck + torsoDir * (0.04f * H), 0.03f * H, sh.skin);                         // neck
  cap(headC, headC, 0.062f * H, sh.skin);                                               // head
  cap(headC + torsoDir * (0.02f * H) + V3{0, 0, -0.012f * H}, headC + torsoDir * (0.02f * H),
      0.058f * H, sh.hair);  // hair
  for (int k = 0; k < 2; ++k) {
    const float sgn = k == 0 ? 1.0f : -1.0f;  // right, left
    // Arms hang from the shoulders and follow the torso's pitch.
    const V3 shoulder = sh0 + side * (sgn * shoulderHalf);
    auto tilt = [&](V3 d) {  // rotate a body-frame direction by the torso pitch
      const float c = std::cos(g.torsoPitch), s = std::sin(g.torsoPitch);
      return V3{d.x, d.y * c - d.z * s, d.y * s + d.z * c};
    };
    const V3 elbow = shoulder + tilt(limbDir(g.armFlex[k], g.armAbd[k], sgn)) * (0.186f * H);
    const V3 wrist = elbow + tilt(limbDir(g.foreFlex[k], g.foreAbd[k], sgn)) * (0.146f * H);
    const V3 hand = wrist + tilt(limbDir(g.foreFlex[k], g.foreAbd[k], sgn)) * (0.07f * H);
    cap(shoulder, elbow, 0.030f * H * B, sh.shirt);
    cap(elbow, wrist, 0.024f * H * B, sh.skin);
    cap(wrist, hand, 0.026f * H, sh.skin);
    const V3 hip = pelvis + side * (sgn * hipHalf);
    const V3 knee = hip + limbDir(g.thighFlex[k], g.thighAbd[k], sgn) * (0.245f * H);
    const V3 ankle =
        knee + limbDir(g.thighFlex[k] - g.kneeBend[k], g.thighAbd[k], sgn) * (0.246f * H);
    cap(hip, knee, 0.048f * H * B, sh.pants);
    cap(knee, ankle, 0.036f * H * B, sh.pants);
    cap(ankle, ankle + V3{0, -0.015f * H, 0.09f * H}, 0.025f * H, sh.shoes);
  }
  for (auto& c : local)
    out.push_back({toWorld(root, yaw, c.a), toWorld(root, yaw, c.b), c.radius, c.albedo});
}

void poseRobot(V3 root, float yaw, float phase, std::vector<Capsule>& out) {
  const Rgbf white{0.85f, 0.85f, 0.88f}, grey{0.35f, 0.36f, 0.4f};
  const float p = 2 * kPi * phase;
  std::vector<Capsule> local;
  const V3 pelvis{0, 0.26f, 0}, neck{0, 0.46f, 0};
  local.push_back({pelvis, neck, 0.075f, white});
  local.push_back({neck + V3{0, 0.07f, 0}, neck + V3{0, 0.07f, 0}, 0.065f, white});
  for (int k = 0; k < 2; ++k) {
    const float sgn = k == 0 ? 1.0f : -1.0f;
    const V3 sh = neck + V3{sgn * 0.09f, -0.02f, 0};
    const V3 el = sh + limbDir(rad(40) * std::sin(p + k * kPi), rad(20), sgn) * 0.1f;
    local.push_back({sh, el, 0.025f, white});
    local.push_back({el, el + limbDir(rad(60), rad(10), sgn) * 0.1f, 0.02f, grey});
    const V3 hip = pelvis + V3{sgn * 0.05f, 0, 0};
    const V3 knee = hip + limbDir(rad(15) * std::sin(p + k * kPi), 0, sgn) * 0.12f;
    local.push_back({hip, knee, 0.03f, white});
    local.push_back({knee, V3{knee.x, 0.02f, knee.z}, 0.028f, grey});
  }
  for (auto& c : local)
    out.push_back({toWorld(root, yaw, c.a), toWorld(root, yaw, c.b), c.radius, c.albedo});
}

}  // namespace adhuc::sim
