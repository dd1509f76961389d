#include "sources/simulator/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

namespace adhuc::sim {

namespace {

constexpr int kMaxPeople = 8;

// A table of standard normal samples, indexed by counter-based hashes: fast,
// deterministic noise (Box-Muller once, at start).
const std::array<float, 65536>& normals() {
  static const std::array<float, 65536> table = [] {
    std::array<float, 65536> t{};
    for (std::size_t i = 0; i < t.size(); i += 2) {
      const float u1 = (unitFloat(mix64(i)) + 1e-7f), u2 = unitFloat(mix64(i + 77777));
      const float r = std::sqrt(-2.0f * std::log(u1));
      t[i] = r * std::cos(6.2831853f * u2);
      t[i + 1] = r * std::sin(6.2831853f * u2);
    }
    return t;
  }();
  return table;
}

struct Hit {
  float t;  // along the normalized ray
  V3 n;     // surface normal (world)
  Rgbf albedo;
  int object;  // person index, or an ObjectLabel
  bool emissive;
};

bool hitCapsule(V3 ro, V3 rd, const Capsule& c, float& t, V3& n) {
  const V3 ba = c.b - c.a, oa = ro - c.a;
  const float baba = dot(ba, ba), bard = dot(ba, rd), baoa = dot(ba, oa), rdoa = dot(rd, oa),
              oaoa = dot(oa, oa), r = c.radius;
  float tt = -1;
  if (baba > 1e-10f) {
    const float a = baba - bard * bard, b = baba * rdoa - baoa * bard,
                cc = baba * oaoa - baoa * baoa - r * r * baba;
    const float h = b * b - a * cc;
    if (h >= 0 && a > 1e-12f) {
      const float t0 = (-b - std::sqrt(h)) / a, y = baoa + t0 * bard;
      if (y > 0 && y < baba && t0 > 0) tt = t0;
    }
  }
  if (tt < 0) {  // the spherical caps
    for (const V3& centre : {c.a, c.b}) {
      const V3 oc = ro - centre;
      const float b = dot(rd, oc), cc = dot(oc, oc) - r * r, h = b * b - cc;
      if (h < 0) continue;
      const float t0 = -b - std::sqrt(h);
      if (t0 > 0 && (tt < 0 || t0 < tt)) tt = t0;
    }
  }
  if (tt < 0) return false;
  t = tt;
  const V3 p = ro + rd * tt;
  float k = baba > 1e-10f ? dot(p - c.a, ba) / baba : 0.0f;
  k = std::clamp(k, 0.0f, 1.0f);
  n = normalize(p - (c.a + ba * k));
  return true;
}

bool hitBox(V3 ro, V3 rd, const Box& b, float& t, V3& n, bool& front) {
  float t0 = 0, t1 = 1e30f;
  int axis = -1;
  float sign = 0;
  const float o[3] = {ro.x, ro.y, ro.z}, d[3] = {rd.x, rd.y, rd.z},
              lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12f) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    float ta = (lo[i] - o[i]) / d[i], tb = (hi[i] - o[i]) / d[i];
    float s = -1;
    if (ta > tb) std::swap(ta, tb), s = 1;
    if (ta > t0) t0 = ta, axis = i, sign = s;
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // inside
  t = t0;
  n = {axis == 0 ? sign : 0.0f, axis == 1 ? sign : 0.0f, axis == 2 ? sign : 0.0f};
  front = axis == 2 && sign < 0;
  return true;
}

// Static textures of the room, from world coordinates: planks, wallpaper.
Rgbf roomAlbedo(int surface, V3 p) {
  auto h = [](int a, int b) { return unitFloat(hash4(a, b, 17, 4242)); };
  switch (surface) {
    case 0: {  // floor: wooden planks 0.18 m wide, 1.2 m long
      const int plank = int(std::floor(p.x / 0.18f));
      const int seg = int(std::floor(p.z / 1.2f + 0.37f * plank));
      const float v = 0.85f + 0.3f * h(plank, seg);
      const float grain = 0.06f * std::sin(p.z * 40.0f + 3.0f * plank);
      return {0.55f * v + grain, 0.38f * v + grain, 0.22f * v};
    }
    case 1:  // ceiling, with light panels
      return (std::fmod(std::abs(p.x) + 0.3f, 2.0f) < 0.6f && std::fmod(std::abs(p.z), 2.5f) < 0.6f)
                 ? Rgbf{1.0f, 1.0f, 0.97f}
                 : Rgbf{0.82f, 0.82f, 0.8f};
    default: {  // walls: wallpaper stripes
      const float u = surface == 4 ? p.x : p.z;
      const float s = std::fmod(std::abs(u), 0.4f) < 0.2f ? 1.0f : 0.93f;
      return {0.78f * s, 0.72f * s, 0.6f * s};
    }
  }
}

// An animated screen: blocks of colour that change every few frames, a bar
// sweeping down, and a moving bright disc (u, v in [0, 1]).
Rgbf screenColor(int screen, float u, float v, std::int64_t frame) {
  const int bx = int(u * 6), by = int(v * 4), epoch = int(frame / 9);
  const std::uint64_t hsh =
      hash4(std::uint64_t(screen), std::uint64_t(bx), std::uint64_t(by), std::uint64_t(epoch));
  Rgbf c{0.2f + 0.8f * unitFloat(hsh), 0.2f + 0.8f * unitFloat(hsh >> 7),
         0.2f + 0.8f * unitFloat(hsh >> 13)};
  const float bar = std::fmod(float(frame) * 0.021f + 0.3f * screen, 1.0f);
  if (std::abs(v - bar) < 0.06f) c = {1, 1, 1};
  const float cu = 0.5f + 0.35f * std::sin(float(frame) * 0.11f + screen),
              cv = 0.5f + 0.3f * std::cos(float(frame) * 0.07f);
  if ((u - cu) * (u - cu) + (v - cv) * (v - cv) < 0.01f) c = {1.0f, 0.9f, 0.2f};
  return c;
}

struct Project {
  const Pose& cam;
  const CameraIntrinsics& in;
  // Image rectangle that holds a sphere of radius r around world point p; false if behind.
  bool sphere(V3 p, float r, int& x0, int& y0, int& x1, int& y1) const {
    const V3 c = cam.inverseApply(p);
    if (c.z - r < 0.05f) return false;
    const float z = std::max(c.z - r, 0.05f);
    const float u = float(in.fx) * c.x / c.z + float(in.cx),
                v = float(in.fy) * c.y / c.z + float(in.cy);
    const float ru = float(in.fx) * r / z * 1.2f + 2, rv = float(in.fy) * r / z * 1.2f + 2;
    x0 = std::min(x0, int(std::floor(u - ru))), x1 = std::max(x1, int(std::ceil(u + ru)));
    y0 = std::min(y0, int(std::floor(v - rv))), y1 = std::max(y1, int(std::ceil(v + rv)));
    return true;
  }
};

}  // namespace

void render(const SceneFrame& sc, const CameraIntrinsics& cam, const SensorModel& sensor,
            std::uint64_t seed, RgbdFrame& out, std::vector<PersonPixels>& people,
            Image<std::int8_t>* objects) {
  const int W = cam.width, H = cam.height;
  if (objects) *objects = Image<std::int8_t>(W, H, std::int8_t(kRoom));
  out.depthM = Image<float>(W, H);
  out.color = Image<Rgb8>(W, H);
  std::vector<Hit> hits(std::size_t(W) * H);
  std::vector<std::uint8_t> covered(std::size_t(W) * H, 0);
  std::vector<float> idealDepth(std::size_t(W) * H, 0.0f);  // noise-free z, for the sensor's edges
  const V3 ro = sc.camera.t;
  const Project proj{sc.camera, cam};

  // Image rectangles of every object, once per frame.
  struct Rect4 {
    int x0, y0, x1, y1;
  };
  auto fullImage = Rect4{0, 0, W - 1, H - 1};
  std::vector<Rect4> capRect(sc.capsules.size()), boxRect(sc.boxes.size());
  for (std::size_t i = 0; i < sc.capsules.size(); ++i) {
    Rect4 r{1 << 30, 1 << 30, -(1 << 30), -(1 << 30)};
    const auto& c = sc.capsules[i];
    const bool ok = proj.sphere(c.a, c.radius, r.x0, r.y0, r.x1, r.y1) &&
                    proj.sphere(c.b, c.radius, r.x0, r.y0, r.x1, r.y1);
    capRect[i] = ok ? r : fullImage;
  }
  for (std::size_t i = 0; i < sc.boxes.size(); ++i) {
    Rect4 r{1 << 30, 1 << 30, -(1 << 30), -(1 << 30)};
    const auto& b = sc.boxes[i];
    bool ok = true;
    for (int k = 0; k < 8; ++k)
      ok = ok &&
           proj.sphere({k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 4 ? b.hi.z : b.lo.z},
                       0.0f, r.x0, r.y0, r.x1, r.y1);
    boxRect[i] = ok ? r : fullImage;
  }

  const V3 light = normalize({0.3f, -1.0f, -0.4f});
  const auto& gauss = normals();
  const std::uint64_t fseed = hash4(seed, std::uint64_t(sc.frame), 99, 1);
  std::vector<std::vector<PersonPixels>> partial(2, std::vector<PersonPixels>(kMaxPeople));

  auto band = [&](int part, int ya, int yb) {
    auto rayDir = [&](int x, int y, float& invLen) {
      const V3 dc{float((x - cam.cx) / cam.fx), float((y - cam.cy) / cam.fy), 1.0f};
      const float len = length(dc);
      invLen = 1.0f / len;
      return sc.camera.rotate(dc * invLen);
    };
    // The room: floor (0), ceiling (1), side walls (2, 3), back wall (4).
    for (int y = ya; y < yb; ++y)
      for (int x = 0; x < W; ++x) {
        float il;
        const V3 rd = rayDir(x, y, il);
        Hit best{1e30f, {0, 0, 0}, {0, 0, 0}, kRoom, false};
        int surface = -1;
        auto plane = [&](float o, float d, float at, int s, V3 n) {
          if (std::abs(d) < 1e-9f) return;
          const float t = (at - o) / d;
          if (t > 0 && t < best.t) best.t = t, best.n = n, surface = s;
        };
        plane(ro.y, rd.y, 0.0f, 0, {0, -1, 0});
        plane(ro.y, rd.y, -sc.room.height, 1, {0, 1, 0});
        plane(ro.x, rd.x, -sc.room.halfWidth, 2, {1, 0, 0});
        plane(ro.x, rd.x, sc.room.halfWidth, 3, {-1, 0, 0});
        plane(ro.z, rd.z, sc.room.backZ, 4, {0, 0, -1});
        plane(ro.z, rd.z, -2.0f, 5, {0, 0, 1});
        if (surface >= 0) best.albedo = roomAlbedo(surface == 5 ? 4 : surface, ro + rd * best.t);
        hits[std::size_t(y) * W + x] = best;
      }
    for (std::size_t i = 0; i < sc.boxes.size(); ++i) {
      const Box& b = sc.boxes[i];
      const Rect4& r = boxRect[i];
      for (int y = std::max(ya, r.y0); y < std::min(yb, r.y1 + 1); ++y)
        for (int x = std::max(0, r.x0); x <= std::min(W - 1, r.x1); ++x) {
          float il, t;
          V3 n;
          bool front;
          const V3 rd = rayDir(x, y, il);
          Hit& h = hits[std::size_t(y) * W + x];
          if (!hitBox(ro, rd, b, t, n, front) || t >= h.t) continue;
          h = {t, n, b.albedo, b.screen >= 0 ? kScreen : kFurniture, false};
          if (front && b.screen >= 0) {
            const V3 p = ro + rd * t;
            const float u = (p.x - b.lo.x) / (b.hi.x - b.lo.x),
                        v = (p.y - b.lo.y) / (b.hi.y - b.lo.y);
            if (u > 0.04f && u < 0.96f && v > 0.06f && v < 0.94f)
              h.albedo = screenColor(b.screen, u, v, sc.frame), h.emissive = true;
          }
        }
    }
    for (std::size_t i = 0; i < sc.capsules.size(); ++i) {
      const Capsule& c = sc.capsules[i];
      const int owner = sc.owner[i];
      const Rect4& r = capRect[i];
      for (int y = std::max(ya, r.y0); y < std::min(yb, r.y1 + 1); ++y)
        for (int x = std::max(0, r.x0); x <= std::min(W - 1, r.x1); ++x) {
          float il, t;
          V3 n;
          const V3 rd = rayDir(x, y, il);
          if (!hitCapsule(ro, rd, c, t, n)) continue;
          const std::size_t k = std::size_t(y) * W + x;
          if (owner >= 0) covered[k] |= std::uint8_t(1u << owner);
          if (t < hits[k].t) hits[k] = {t, n, c.albedo, owner, false};
        }
    }
    // Ground truth from the ideal image, then shading and the sensor.
    auto& pp = partial[std::size_t(part)];
    for (int y = ya; y < yb; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t k = std::size_t(y) * W + x;
        const Hit& h = hits[k];
        float il;
        rayDir(x, y, il);
        const float z = h.t * il;  // depth along the optical axis
        idealDepth[k] = z;
        if (objects) objects->at(x, y) = std::int8_t(h.object);
        for (int p = 0; p < kMaxPeople; ++p)
          if (covered[k] & (1u << p)) ++pp[std::size_t(p)].covered;
        if (h.object >= 0) {
          PersonPixels& q = pp[std::size_t(h.object)];
          ++q.visible;
          q.x0 = std::min(q.x0, x), q.x1 = std::max(q.x1, x), q.y0 = std::min(q.y0, y),
          q.y1 = std::max(q.y1, y);
          q.sx += (x - cam.cx) * z / cam.fx, q.sy += (y - cam.cy) * z / cam.fy, q.sz += z;
        }
        Rgbf c = h.albedo;
        float shade =
            h.emissive ? 1.0f : (0.42f + 0.58f * std::max(0.0f, dot(h.n, light))) * sc.illumination;
        const std::uint64_t rnd = hash4(fseed, k, 0, 0);
        float zm = z;
        if (sensor.noise) {
          // Khoshelham and Elberink 2012: sigma_z = 1.425e-3 z^2; disparity
          // quantization with a step of 2.85e-3 z^2 (K = 1 / 2.85e-3).
          zm += 1.425e-3f * z * z * gauss[rnd & 0xffff];
          const float K = 350.9f;
          zm = K / std::max(1.0f, std::round(K / zm));
        }
        out.depthM.at(x, y) = (zm >= sensor.minDepthM && zm <= sensor.maxDepthM) ? zm : 0.0f;
        auto chan = [&](float v, int s) {
          float val = v * shade * 255.0f +
                      (sensor.noise ? 2.5f * gauss[(rnd >> (16 + 8 * s)) & 0xffff] : 0.0f);
          return std::uint8_t(std::clamp(val, 0.0f, 255.0f));
        };
        out.color.at(x, y) = {chan(c.r, 0), chan(c.g, 1), chan(c.b, 2)};
      }
    if (!sensor.noise) return;
    // Missing depth: the projector's shadow left of foreground edges (width
    // f b (1/z_f - 1/z_b), baseline b = 7.5 cm), and random drop-outs on
    // depth edges.
    for (int y = ya; y < yb; ++y) {
      float* row = &out.depthM.at(0, y);
      const float* ideal = &idealDepth[std::size_t(y) * W];
      for (int x = 1; x < W; ++x) {
        const float zb = ideal[x - 1], zf = ideal[x];
        const float jump = std::abs(zb - zf);
        if (jump > 0.04f * std::min(zb, zf) + 0.02f &&
            unitFloat(hash4(fseed, std::uint64_t(y) * W + x, 5, 0)) < 0.35f)
          row[x] = row[x - 1] = 0.0f;
        if (zb - zf > 0.1f) {
          const int w = int(float(cam.fx) * 0.075f * (1.0f / zf - 1.0f / zb));
          for (int k = std::max(0, x - w); k < x; ++k)
            if (ideal[k] > zf + 0.05f) row[k] = 0.0f;
        }
      }
    }
  };
  const int mid = H / 2;
  std::thread other(band, 1, mid, H);
  band(0, 0, mid);
  other.join();
  people.assign(kMaxPeople, PersonPixels{});
  for (const auto& part : partial)
    for (int p = 0; p < kMaxPeople; ++p) {
      PersonPixels& a = people[std::size_t(p)];
      const PersonPixels& b = part[std::size_t(p)];
      a.visible += b.visible, a.covered += b.covered;
      a.x0 = std::min(a.x0, b.x0), a.y0 = std::min(a.y0, b.y0), a.x1 = std::max(a.x1, b.x1),
      a.y1 = std::max(a.y1, b.y1);
      a.sx += b.sx, a.sy += b.sy, a.sz += b.sz;
    }
}

}  // namespace adhuc::sim
