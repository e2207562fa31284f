// A C++ program that renders a scene with the rtsss renderer core, without
// Python: a subsurface sphere on a diffuse ground under a point light and a
// sky, rendered with the rtsss integrator (or any other, by option), written
// as a PFM image.
//
//   render_sphere OUT.pfm [name=value ...]      e.g. spp=16 integrator=randomwalk interface=dielectric
//   render_sphere OUT.pfm spp=8 frames=4        a viewer's loop: four frames of two passes each,
//                                                accumulated in the film a CpuScene keeps (the same image)
//
// Built with -DRTSSS_EXAMPLES=ON (it links the target rtsss_render); the
// option names are those of docs/renderer.md.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/scene_input.h"
#include "render/option_table.h"
#include "render/render.h"

using namespace rtsss;
using namespace rtsss::render;

namespace {

// A UV sphere of n rings and 2n segments, outward winding.
MeshInput sphere(Vec3 c, float r, int n, int material, int object) {
    MeshInput m;
    for (int i = 0; i <= n; ++i) {
        const float th = kPi * float(i) / float(n);
        for (int j = 0; j < 2 * n; ++j) {
            const float ph = kPi * float(j) / float(n);
            const Vec3 d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            for (int k = 0; k < 3; ++k) m.positions.push_back(c[k] + r * d[k]);
            for (int k = 0; k < 3; ++k) m.normals.push_back(d[k]);
        }
    }
    auto v = [&](int i, int j) { return i * 2 * n + (j % (2 * n)); };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < 2 * n; ++j) {
            if (i > 0) m.indices.insert(m.indices.end(), {v(i, j), v(i, j + 1), v(i + 1, j)});
            if (i < n - 1) m.indices.insert(m.indices.end(), {v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)});
        }
    m.material = material;
    m.object = object;
    return m;
}

MeshInput ground(float y, float half, int material, int object) {
    MeshInput m;
    m.positions = {-half, y, -half, half, y, -half, half, y, half, -half, y, half};
    m.indices = {0, 2, 1, 0, 3, 2};
    m.material = material;
    m.object = object;
    return m;
}

// name=value -> the option's typed value (true/false, an integer, a number, or a name).
OptionValue parse_value(const std::string& s) {
    if (s == "true" || s == "false") return OptionValue::of(s == "true");
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (end && *end == '\0' && !s.empty() && errno != ERANGE) return OptionValue::of(i);  // (else: a number)
    const double f = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && !s.empty()) return OptionValue::of(f);
    return OptionValue::of(s);
}

// The output file, opened before the render (a bad path fails at once, not after the work): a new .pfm, or
// an existing one with force=true; never another kind of file (the first argument is the output).
FILE* open_output(const std::string& path, bool force) {
    if (path.size() < 5 || path.compare(path.size() - 4, 4, ".pfm") != 0)
        throw std::invalid_argument(path + ": the output must be a .pfm file (the first argument is the output)");
    FILE* f = std::fopen(path.c_str(), force ? "wb" : "wbx");  // (x: fails on an existing file, C11)
    if (!f && errno == EEXIST) throw std::invalid_argument(path + ": exists; give force=true to overwrite it");
    if (!f) throw std::runtime_error(path + ": cannot open for writing (" + std::strerror(errno) + ")");
    return f;
}

// Writes the image; a failed write (a full disk) is an error, and the partial file is removed.
void write_pfm(FILE* f, const std::string& path, const RenderOutput& out) {
    bool ok = std::fprintf(f, "PF\n%d %d\n-1.0\n", out.width, out.height) > 0;
    for (int y = out.height - 1; ok && y >= 0; --y) {  // PFM rows run bottom to top
        const size_t n = size_t(out.width) * 3;
        ok = std::fwrite(out.color.data() + size_t(y) * n, sizeof(float), n, f) == n;
    }
    const int err = ok ? 0 : errno;
    if (std::fclose(f) != 0 && ok) ok = false;
    if (!ok) {
        std::remove(path.c_str());
        throw std::runtime_error(path + ": write failed (" + std::strerror(err ? err : errno) + ")");
    }
}

// frames=N: the whole text an integer in [1, 2^31).
int parse_frames(const std::string& text) {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE || v < 1 || v > 2147483647LL)
        throw std::invalid_argument("frames = " + text + ": expected an integer >= 1");
    return int(v);
}

// The name=value arguments after the output: the renderer's options into rs, and frames and force.
void read_arguments(int argc, char** argv, RenderSettings& rs, int& frames, bool& force) {
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const size_t eq = a.find('=');
        if (eq == std::string::npos) throw std::invalid_argument(a + ": expected name=value");
        const std::string name = a.substr(0, eq), value = a.substr(eq + 1);
        if (name == "frames") {
            frames = parse_frames(value);
        } else if (name == "force") {
            if (value != "true" && value != "false")
                throw std::invalid_argument("force = " + value + ": expected true or false");
            force = value == "true";
        } else {
            set_option(rs, name, parse_value(value));
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    const std::string first = argc >= 2 ? argv[1] : "";
    if (argc < 2 || first == "-h" || first == "--help") {
        std::fprintf(argc < 2 ? stderr : stdout,
                     "usage: %s OUT.pfm [name=value ...]\n"
                     "Renders a built-in scene (a skin sphere on a floor) to OUT.pfm, a new file (force=true\n"
                     "overwrites one). Options: the renderer's (docs/renderer.md), frames=N (accumulate N frames),\n"
                     "force=true.\n", argv[0]);
        return argc < 2 ? 2 : 0;
    }
    FILE* output = nullptr;  // open from before the render until written (removed if the render fails)
    try {
        RenderSettings rs;
        rs.spp = 8;
        int frames = 0;  // 0: one render
        bool force = false;
        read_arguments(argc, argv, rs, frames, force);
        if (frames > 0 && rs.spp % frames != 0)
            throw std::invalid_argument("frames = " + std::to_string(frames) + " does not divide spp = " +
                                        std::to_string(rs.spp));
        check_settings(rs);
        output = open_output(first, force);

        MaterialDesc skin = default_material(MaterialType::subsurface);  // the SDK's skin
        skin.sss.scale = 0.05f;
        MaterialDesc floor = default_material(MaterialType::diffuse);
        std::vector<Material> materials = {prepare_material(skin, rs, "materials[0]"),
                                           prepare_material(floor, rs, "materials[1]")};
        std::vector<MeshInput> meshes = {sphere(Vec3(0.f, 0.f, 0.f), 0.5f, 48, 0, 0), ground(-0.5f, 3.f, 1, 1)};
        Light point;
        point.type = LightType::point;
        point.position = Vec3(1.5f, 2.f, 1.f);
        point.color = Spectrum(6.f);
        Light sky;
        sky.type = LightType::constant;
        sky.color = Spectrum(0.3f, 0.35f, 0.4f);
        CameraInput cam;
        cam.position = Vec3(0.f, 0.4f, 2.6f);
        cam.look_at = Vec3(0.f, 0.f, 0.f);
        cam.up = Vec3(0.f, 1.f, 0.f);
        cam.fov = 40.f;
        cam.width = 96;
        cam.height = 72;

        const SceneData scene(cam, std::move(materials), meshes, {point, sky}, {});
        RenderOutput out;
        if (frames == 0) {
            out = render_cpu(scene, rs.integrator, rs.spp, rs.seed, rs.threads, nullptr, rs.backend.tracer);
        } else {  // the scene's tracer built once; each frame adds its passes to the kept film
            CpuScene session(scene, rs.backend.tracer);
            for (int f = 0; f < frames; ++f)
                out = session.accumulate(scene, rs.integrator, rs.spp / frames, rs.seed, rs.threads, nullptr, 0,
                                         kLayerColor);
        }
        FILE* f = output;
        output = nullptr;  // (write_pfm closes it, or removes the partial file)
        write_pfm(f, first, out);
        double sum = 0.0;
        for (float v : out.color) sum += double(v);
        std::printf("%d x %d, %d spp, mean %.6f\n", out.width, out.height, out.spp, sum / double(out.color.size()));
    } catch (const std::exception& e) {
        if (output) {  // opened, never written: no empty file left behind
            std::fclose(output);
            std::remove(first.c_str());
        }
        std::fprintf(stderr, "render_sphere: %s\n", e.what());
        return 1;
    }
    return 0;
}
