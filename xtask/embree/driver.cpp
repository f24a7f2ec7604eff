// Embree's half of `cargo xtask bench-embree` (rt's half is
// crates/rt-scene/examples/embree_rays.rs): the triangles and rays that rt exported,
// through Embree 3 (`rtcIntersect1`, or `rtcIntersect8` with `packets`), timed as rt
// times itself: BUILDS builds (median reported), then PASSES passes per ray set with
// threads pulling chunks of 1,024 consecutive rays from an atomic counter.
//
//   driver DIR THREADS [packets]
//
// prints `set NAME threads T mrays M hits H build_s B bytes_per_tri P` per set (P: the
// bytes Embree reported allocating for the scene, per triangle) and writes
// DIR/embree-NAME.t (each ray's hit distance as f32, infinity for a miss).
// Written for this project; Embree is only its library.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

static const size_t CHUNK = 1024;
static const int PASSES = 5;
static const int BUILDS = 3;

static std::vector<unsigned char> read_file(const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) { std::perror(path.c_str()); std::exit(2); }
    std::vector<unsigned char> bytes;
    unsigned char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    std::fclose(f);
    return bytes;
}

static uint32_t u32_at(const std::vector<unsigned char>& b, size_t k) {
    uint32_t v; std::memcpy(&v, &b[k], 4); return v;
}

static std::atomic<long long> allocated{0};
static bool monitor(void*, ssize_t bytes, bool) { allocated += bytes; return true; }

static double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int main(int argc, char** argv) {
    if (argc < 3) { std::fprintf(stderr, "usage: driver DIR THREADS [packets]\n"); return 2; }
    std::string dir = argv[1];
    int threads = std::atoi(argv[2]);
    bool packets = argc > 3 && std::string(argv[3]) == "packets";

    std::vector<unsigned char> mesh = read_file(dir + "/mesh.bin");
    uint32_t np = u32_at(mesh, 0), nt = u32_at(mesh, 4);
    const float* points = reinterpret_cast<const float*>(&mesh[8]);
    const uint32_t* tris = reinterpret_cast<const uint32_t*>(&mesh[8 + 12 * size_t(np)]);

    // Embree's own threads for the build: as many as ours.
    std::string config = "threads=" + std::to_string(threads);
    RTCDevice device = rtcNewDevice(config.c_str());
    if (!device) { std::fprintf(stderr, "rtcNewDevice failed\n"); return 3; }
    rtcSetDeviceMemoryMonitorFunction(device, monitor, nullptr);

    std::vector<double> builds;
    RTCScene scene = nullptr;
    long long scene_bytes = 0;
    for (int b = 0; b < BUILDS; b++) {
        if (scene) rtcReleaseScene(scene);
        long long before = allocated.load();
        auto start = std::chrono::steady_clock::now();
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), np));
        std::memcpy(vb, points, 12 * size_t(np));
        uint32_t* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
        std::memcpy(ib, tris, 12 * size_t(nt));
        rtcCommitGeometry(geom);
        rtcAttachGeometry(scene, geom);
        rtcReleaseGeometry(geom);
        rtcCommitScene(scene);
        builds.push_back(seconds_since(start));
        scene_bytes = allocated.load() - before;
    }
    double build = median(builds);

    for (const char* name : {"camera", "incoherent"}) {
        std::vector<unsigned char> rb = read_file(dir + "/" + name + ".rays");
        size_t n = u32_at(rb, 0);
        const float* rays = reinterpret_cast<const float*>(&rb[4]);
        std::vector<float> t(n);
        std::vector<double> times;
        for (int p = 0; p < PASSES; p++) {
            std::atomic<size_t> next{0};
            auto work = [&]() {
                RTCIntersectContext context;
                rtcInitIntersectContext(&context);
                for (;;) {
                    size_t k = next.fetch_add(1);
                    size_t lo = k * CHUNK;
                    if (lo >= n) break;
                    size_t hi = std::min(n, lo + CHUNK);
                    if (!packets) {
                        for (size_t i = lo; i < hi; i++) {
                            RTCRayHit rh;
                            const float* r = rays + 6 * i;
                            rh.ray.org_x = r[0]; rh.ray.org_y = r[1]; rh.ray.org_z = r[2];
                            rh.ray.dir_x = r[3]; rh.ray.dir_y = r[4]; rh.ray.dir_z = r[5];
                            rh.ray.tnear = 0.0f;
                            rh.ray.tfar = std::numeric_limits<float>::infinity();
                            rh.ray.mask = 0xffffffffu; rh.ray.flags = 0; rh.ray.time = 0.0f;
                            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                            rtcIntersect1(scene, &context, &rh);
                            t[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID
                                       ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
                        }
                    } else {
                        for (size_t i = lo; i < hi; i += 8) {
                            alignas(32) RTCRayHit8 rh;
                            alignas(32) int valid[8];
                            for (int j = 0; j < 8; j++) {
                                size_t q = i + j;
                                valid[j] = q < hi ? -1 : 0;
                                const float* r = rays + 6 * (q < hi ? q : lo);
                                rh.ray.org_x[j] = r[0]; rh.ray.org_y[j] = r[1]; rh.ray.org_z[j] = r[2];
                                rh.ray.dir_x[j] = r[3]; rh.ray.dir_y[j] = r[4]; rh.ray.dir_z[j] = r[5];
                                rh.ray.tnear[j] = 0.0f;
                                rh.ray.tfar[j] = std::numeric_limits<float>::infinity();
                                rh.ray.mask[j] = 0xffffffffu; rh.ray.flags[j] = 0; rh.ray.time[j] = 0.0f;
                                rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
                                rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
                            }
                            rtcIntersect8(valid, scene, &context, &rh);
                            for (int j = 0; j < 8 && i + j < hi; j++)
                                t[i + j] = rh.hit.geomID[j] == RTC_INVALID_GEOMETRY_ID
                                               ? std::numeric_limits<float>::infinity() : rh.ray.tfar[j];
                        }
                    }
                }
            };
            auto start = std::chrono::steady_clock::now();
            std::vector<std::thread> pool;
            for (int w = 0; w < threads; w++) pool.emplace_back(work);
            for (auto& w : pool) w.join();
            times.push_back(seconds_since(start));
        }
        size_t hits = 0;
        for (float v : t) hits += std::isfinite(v);
        std::printf("set %s threads %d mrays %.3f hits %zu build_s %.4f bytes_per_tri %.1f\n", name,
                    threads, double(n) / median(times) / 1e6, hits, build,
                    double(scene_bytes) / double(nt));
        std::string out = dir + "/embree-" + name + (packets ? "-8" : "") + ".t";
        FILE* f = std::fopen(out.c_str(), "wb");
        if (!f || std::fwrite(t.data(), 4, n, f) != n) { std::perror(out.c_str()); return 4; }
        std::fclose(f);
    }
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
    return 0;
}
