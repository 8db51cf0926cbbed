// `conifer view`: a window onto the same renderer and framebuffers as `render`; the window
// only presents (glsl/present.frag, the exact sRGB encode) and draws the Dear ImGui panel.
// The camera is viewer::FlyCamera (pure logic, tested without a window); paths are
// viewer::CameraPath. Without a display it says so and exits 3, pointing to `render`.
#include "app/cli_util.hpp"
#include "app/render_path.hpp"
#include "bench/tree_metrics.hpp"
#include "gl/shader_library.hpp"
#include "image/color.hpp"
#include "image/image_diff.hpp"
#include "image/image_file.hpp"
#include "platform/window.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "viewer/camera_path.hpp"
#include "viewer/fly_camera.hpp"
#include "viewer/frame_budget.hpp"
#include "viewer/frame_time_history.hpp"
#include "viewer/input_script.hpp"
#include "world/world.hpp"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace conifer::app {

namespace {

namespace fs = std::filesystem;

constexpr double kDefaultBudgetMs = 100;

struct ViewOptions {
    std::string scene;
    std::string vsync = "on";
    int frames = 0; // 0: until closed
    std::string size;
    std::string play;
    std::string script;
    std::string level;
    bool loop = false;
    double fixedDt = 0; // 0: wall-clock frame time
    std::string screenshotAtEnd, windowShotAtEnd;
    std::string recordTo;
    bool noPanel = false;
    // The frame budget, on by default (docs/viewer.md): a viewer holds its frame rate; 0 turns
    // it off (full quality every frame).
    double budgetMs = kDefaultBudgetMs;
    double crownResolution = -1; // -1: the scene's lod.crown_resolution
};

// A scene and the renderer drawing it. The renderer keeps a reference to the scene (it reads
// the lights every frame), so both live here together, scene first, and are replaced together.
struct Loaded {
    std::unique_ptr<scene::Scene> scene;
    std::unique_ptr<render::FrameRenderer> renderer;
};

Loaded buildLoaded(const gl::ShaderLibrary& shaders, scene::Scene scene, std::optional<world::World> world = {}) {
    Loaded l;
    l.scene = std::make_unique<scene::Scene>(std::move(scene));
    l.renderer = world ? std::make_unique<render::FrameRenderer>(shaders, *l.scene, std::move(*world))
                       : std::make_unique<render::FrameRenderer>(shaders, *l.scene);
    l.renderer->setLod(l.scene->lod); // as `render` does: the scene's levels, not the level-0 start
    l.renderer->setWaitForLodCounts(false); // the panel's level counts two frames late, no stall
    return l;
}

viewer::CameraPose poseOf(const scene::Scene& s) {
    return {s.camera.eye, s.camera.target, static_cast<float>(s.camera.fovDegrees)};
}

render::CameraView cameraViewOf(const scene::Scene& s, const viewer::CameraPose& p) {
    render::CameraView c = render::sceneCamera(s); // near and far from the scene
    c.eye = p.eye;
    c.target = p.target;
    c.fovYDegrees = p.fovYDegrees;
    return c;
}

std::string timestampName(const std::string& prefix, const std::string& ext) {
    const std::time_t t = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y%m%d_%H%M%S", std::localtime(&t));
    std::string name = prefix + buf;
    for (int i = 1; fs::exists(name + ext); ++i) name = prefix + buf + "_" + std::to_string(i);
    return name + ext;
}

// The .lsys files a prototype can switch to: the shipped ones and those beside the scene.
std::vector<fs::path> grammarChoices(const scene::Scene& s) {
    std::vector<fs::path> out;
    std::vector<fs::path> dirs{scene::defaultAssetsRoot() / "grammars"};
    for (const auto& p : s.prototypes) dirs.push_back(p.grammar.parent_path());
    for (const fs::path& d : dirs) {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(d, ec)) {
            if (e.path().extension() != ".lsys") continue;
            const fs::path c = fs::weakly_canonical(e.path(), ec);
            if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

class Viewer {
public:
    Viewer(const ViewOptions& o, scene::Scene scene, std::optional<viewer::CameraPath> play,
           std::optional<viewer::InputScript> script)
        : o_(o), window_(windowSize(o, scene).x, windowSize(o, scene).y, "conifer — " + scene.file, o.vsync == "on"),
          shaders_(gl::defaultGlslRoot()), loaded_(buildLoaded(shaders_, std::move(scene))),
          present_(shaders_.program({"fullscreen.vert", "present.frag"})), emptyVao_(gl::VertexArray::create()),
          target_(1, 1), supersampler_(shaders_),
          camera_(poseOf(*loaded_.scene), 20.0f, {},
                  [this](float x, float z) { return loaded_.renderer->terrain().height(x, z); }),
          play_(std::move(play)), script_(std::move(script)), showPanel_(!o.noPanel), budget_(o.budgetMs),
          grammars_(grammarChoices(*loaded_.scene)) {
        resetEditors();
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr; // no imgui.ini left in the working directory
        ImGui::StyleColorsDark();
        // After the window's own callbacks: the GLFW backend chains to them.
        ImGui_ImplGlfw_InitForOpenGL(window_.handle(), true);
        ImGui_ImplOpenGL3_Init("#version 450 core");
    }
    ~Viewer() {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    Viewer(const Viewer&) = delete;
    Viewer& operator=(const Viewer&) = delete;

    int run();

private:
    static glm::ivec2 windowSize(const ViewOptions& o, const scene::Scene& s) {
        if (o.size.empty()) return {s.image.width, s.image.height};
        const auto [w, h] = parseSize("--size", o.size);
        return {w, h};
    }
    void resetEditors();
    void handleKeys(const ImGuiIO& io, const std::vector<int>& keys);
    viewer::FlyInput flyInput(const ImGuiIO& io, glm::vec2 cursorDelta) const;
    void drawPanel();
    void drawStatistics();
    void drawFrameTimeGraph();
    void drawCameraControls();
    void drawLightControls();
    void drawMaterialControls();
    void drawForestControls();
    void drawLodControls();
    void drawSceneControls();
    void reloadScene();
    void saveLights();
    void rebuildForest();
    void rebuild(scene::Scene next, std::optional<world::World> world, const std::string& what);
    void toggleRecording();
    bool screenshot(const std::string& file);
    void windowShot(const std::string& file);
    void applyBudget(float frameMs);
    void measureBudgetError();
    void message(const std::string& m) {
        status_ = m;
        std::cout << "conifer view: " << m << std::endl;
    }

    const ViewOptions& o_;
    platform::Window window_;
    gl::ShaderLibrary shaders_;
    Loaded loaded_;
    gl::Program present_;
    gl::VertexArray emptyVao_;
    render::RenderTarget target_;
    render::Supersampler supersampler_;
    viewer::FlyCamera camera_;
    viewer::CameraPose pose_;
    std::optional<viewer::CameraPath> play_;
    std::optional<viewer::InputScript> script_;
    double playTime_ = 0;
    viewer::PathRecorder recorder_;
    double clock_ = 0; // seconds since start: wall, or frames x --fixed-dt
    bool showPanel_;
    std::string status_, error_;
    viewer::FrameTimeHistory frameMs_{300}, cpuMs_{300}, gpuMs_{300};
    // Frame budget (--budget-ms, panel): the factor on the LOD limits, and what it costs
    // against full quality, measured once each time the scale settles (measureBudgetError).
    viewer::FrameBudget budget_;
    double budgetMeasuredScale_ = 1, budgetMeasuredResolution_ = 1;
    std::string budgetError_;
    // Editors of settings that need a rebuild (applied with a button, not per keystroke).
    int treeCount_ = 0, seed_ = 1;
    std::vector<int> grammarIndex_;
    std::vector<fs::path> grammars_;
};

void Viewer::resetEditors() {
    const scene::Scene& s = *loaded_.scene;
    treeCount_ = s.forest.count;
    seed_ = static_cast<int>(s.seed);
    grammarIndex_.assign(s.prototypes.size(), -1);
    for (std::size_t i = 0; i < s.prototypes.size(); ++i) {
        std::error_code ec;
        const fs::path g = fs::weakly_canonical(s.prototypes[i].grammar, ec);
        const auto it = std::find(grammars_.begin(), grammars_.end(), g);
        if (it != grammars_.end()) grammarIndex_[i] = static_cast<int>(it - grammars_.begin());
    }
}

void Viewer::rebuild(scene::Scene next, std::optional<world::World> world, const std::string& what) {
    // Build the new pair completely before dropping the old one: a failure leaves the old
    // scene on screen and the error in the panel.
    try {
        const auto start = std::chrono::steady_clock::now();
        Loaded fresh = buildLoaded(shaders_, std::move(next), std::move(world));
        loaded_.renderer = std::move(fresh.renderer); // the old renderer first: it refers to the old scene
        loaded_.scene = std::move(fresh.scene);
        error_.clear();
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        message(what + " in " + std::to_string(static_cast<int>(s * 1000)) + " ms (" +
                std::to_string(loaded_.renderer->world().instances.size()) + " trees)");
    } catch (const std::exception& e) { // InputError from the scene or grammar, or a GL error
        error_ = what + " failed: " + e.what();
        std::cerr << "conifer view: " << error_ << std::endl;
    }
    grammars_ = grammarChoices(*loaded_.scene);
    resetEditors();
}

void Viewer::reloadScene() {
    const std::string file = loaded_.scene->file;
    try {
        scene::Scene s = file == "<default>" ? scene::loadDefaultScene() : scene::loadScene(file);
        rebuild(std::move(s), std::nullopt, "reloaded " + file);
    } catch (const std::exception& e) {
        error_ = "reload failed, the previous scene stays: " + std::string(e.what());
        std::cerr << "conifer view: " << error_ << std::endl;
    }
}

void Viewer::toggleRecording() {
    if (!recorder_.recording()) {
        recorder_.start(clock_, loaded_.scene->file);
        recorder_.add(clock_, pose_);
        message("recording the camera path (P stops)");
        return;
    }
    const viewer::CameraPath path = recorder_.stop(clock_, pose_);
    const std::string file = o_.recordTo.empty() ? timestampName("camera_path_", ".json") : o_.recordTo;
    try {
        viewer::saveCameraPath(file, path);
        message("camera path with " + std::to_string(path.keyframes.size()) + " keyframes (" +
                std::to_string(path.durationSeconds()) + " s) written to " + file);
    } catch (const InputError& e) {
        error_ = e.what();
    }
}

bool Viewer::screenshot(const std::string& file) {
    // The capture path of `conifer render`: the Supersampler with the scene's samples per
    // pixel, at the window's size, the same metadata.
    try {
        const scene::Scene& s = *loaded_.scene;
        const render::CameraView cam = cameraViewOf(s, pose_);
        const glm::ivec2 size = window_.framebufferSize();
        // Full quality whatever the frame budget: the budget is for flying, not for images.
        const double scale = loaded_.renderer->lodScale(), resolution = loaded_.renderer->crownResolution();
        loaded_.renderer->setLodScale(1);
        loaded_.renderer->setCrownResolution(s.lod.crownResolution); // the scene's, 1 unless asked
        const image::LinearImage img = supersampler_.render(*loaded_.renderer, cam, size.x, size.y,
                                                            s.image.samplesPerPixel);
        loaded_.renderer->setLodScale(scale);
        loaded_.renderer->setCrownResolution(resolution);
        image::writeImage(file, img, captureMetadata(s, cam, s.image.samplesPerPixel, window_.info()));
        message("screenshot " + std::to_string(size.x) + "x" + std::to_string(size.y) + " written to " +
                fs::absolute(file).string());
        return true;
    } catch (const InputError& e) {
        error_ = std::string("screenshot failed: ") + e.what();
        std::cerr << "conifer view: " << error_ << std::endl;
        return false;
    }
}

void Viewer::applyBudget(float frameMs) {
    const double sceneResolution = loaded_.scene->lod.crownResolution;
    if (!budget_.active()) {
        if (loaded_.renderer->lodScale() != 1) loaded_.renderer->setLodScale(1);
        if (loaded_.renderer->crownResolution() != sceneResolution) loaded_.renderer->setCrownResolution(sceneResolution);
        budgetMeasuredScale_ = 1;
        budgetMeasuredResolution_ = sceneResolution;
        return;
    }
    // The limits stop paying where no tree could move to a coarser level: all at level 4 (or a
    // forced level). Then the budget lowers the crowns' resolution instead.
    const render::FrameStats& st = loaded_.renderer->stats();
    const std::size_t belowLevel4 = st.treesPerLevel[0] + st.treesPerLevel[1] + st.treesPerLevel[2] + st.treesPerLevel[3];
    const bool limitsAtFloor = st.level >= 0 || (belowLevel4 == 0 && st.treesPerLevel[4] > 0);
    loaded_.renderer->setLodScale(budget_.update(frameMs, limitsAtFloor, st.treesPerLevel[4] > 0));
    loaded_.renderer->setCrownResolution(std::min(sceneResolution, budget_.crownResolution()));
}

// The budget's cost in image error: the frame just drawn (at the budget's scale) against the
// same view at full quality, both one sample per pixel: PSNR, SSIM and the tree signal on the
// tree pixels (those the trees change at full quality, against the view without trees), PSNR
// and SSIM of the whole frame, and how many trees went to a coarser level. Costs two extra
// frames (one of them tree-less), once per settled budget.
void Viewer::measureBudgetError() {
    const double scale = budget_.scale(), resolution = loaded_.renderer->crownResolution();
    const double fullResolution = loaded_.scene->lod.crownResolution;
    budgetMeasuredScale_ = scale;
    budgetMeasuredResolution_ = resolution;
    const render::FrameStats cut = loaded_.renderer->stats();
    const image::LinearImage cutImage = target_.read();
    // The same view without trees first (the stats left are the full-quality frame's): the
    // tree pixels (bench/tree_metrics.hpp) and their signal.
    render::RenderTarget bare(target_.width(), target_.height());
    loaded_.renderer->setDrawTrees(false);
    loaded_.renderer->render(cameraViewOf(*loaded_.scene, pose_), bare);
    loaded_.renderer->setDrawTrees(true);
    render::RenderTarget full(target_.width(), target_.height());
    loaded_.renderer->setLodScale(1);
    loaded_.renderer->setCrownResolution(fullResolution);
    loaded_.renderer->render(cameraViewOf(*loaded_.scene, pose_), full);
    const render::FrameStats fullStats = loaded_.renderer->stats();
    loaded_.renderer->setLodScale(scale);
    loaded_.renderer->setCrownResolution(resolution);
    const image::LinearImage fullImage = full.read(), bareImage = bare.read();
    const bench::TreeMask mask = bench::treeMask(fullImage, bareImage);
    const bench::TreeErrorSums trees = bench::treeErrorSums(cutImage, bareImage, fullImage, bareImage, mask);
    const image::DiffResult d = image::diffImages(fullImage, cutImage, image::DiffThresholds{1.0f, 100.0f, 1e30f});
    char text[640];
    std::snprintf(text, sizeof text,
                  "frame budget %.0f ms: LOD limits x%.2f (lim1 %.1f m, lim2 %.1f m, lim3 %.1f m), crowns at %.3g of "
                  "the resolution (%dx%d), trees at levels 1/2/3/4 %zu/%zu/%zu/%zu (full quality %zu/%zu/%zu/%zu); "
                  "vs full quality on the tree pixels (%.0f %% of the frame) PSNR %.1f dB, SSIM %.4f, tree signal "
                  "%+.2f %%; whole frame PSNR %.1f dB, SSIM %.4f, RMSE %.4f",
                  budget_.budgetMs(), scale, cut.lim1World, cut.lim2World, cut.lim3World, resolution,
                  render::treeLayerSize(target_.width(), resolution), render::treeLayerSize(target_.height(), resolution),
                  cut.treesPerLevel[1],
                  cut.treesPerLevel[2], cut.treesPerLevel[3], cut.treesPerLevel[4], fullStats.treesPerLevel[1],
                  fullStats.treesPerLevel[2], fullStats.treesPerLevel[3], fullStats.treesPerLevel[4],
                  100.0 * mask.fraction(), trees.psnrDb(), trees.meanSsim(), 100.0 * trees.signalError(), d.psnrDb,
                  d.ssim, d.rmse);
    budgetError_ = scale < 1 || resolution < fullResolution ? text : "frame budget " + std::to_string(static_cast<int>(budget_.budgetMs())) +
                                          " ms: met at full quality";
    message(budgetError_);
}

void Viewer::windowShot(const std::string& file) {
    // The default framebuffer holds sRGB-encoded 8-bit values (present.frag); decoding them
    // exactly lets the PNG writer encode them back to the same codes.
    int w = 0, h = 0;
    const std::vector<unsigned char> rgba = window_.readBackBufferRgba8(w, h);
    image::LinearImage img{w, h, std::vector<float>(rgba.size())};
    for (std::size_t i = 0; i < rgba.size(); ++i)
        img.rgba[i] = i % 4 == 3 ? 1.0f : image::srgbToLinear(static_cast<float>(rgba[i]) / 255.0f);
    const scene::Scene& s = *loaded_.scene;
    image::Metadata meta = captureMetadata(s, cameraViewOf(s, pose_), 1, window_.info());
    meta["conifer:capture"] = "window";
    image::writeImage(file, img, meta);
    message("window image written to " + file);
}

int glfwKeyOf(const std::string& name) { // the names viewer::InputScript accepts
    if (name == "P") return GLFW_KEY_P;
    if (name == "F1") return GLFW_KEY_F1;
    if (name == "F12") return GLFW_KEY_F12;
    if (name == "Home") return GLFW_KEY_HOME;
    if (name == "R") return GLFW_KEY_R;
    if (name == "C") return GLFW_KEY_C;
    return GLFW_KEY_ESCAPE;
}

void Viewer::handleKeys(const ImGuiIO& io, const std::vector<int>& keys) {
    for (int key : keys) {
        if (key == GLFW_KEY_ESCAPE) window_.requestClose();
        if (io.WantCaptureKeyboard) continue; // typing in a field
        switch (key) {
        case GLFW_KEY_F1: showPanel_ = !showPanel_; break;
        case GLFW_KEY_F12: screenshot(timestampName("conifer_", ".png")); break;
        case GLFW_KEY_P: toggleRecording(); break;
        case GLFW_KEY_R: reloadScene(); break;
        case GLFW_KEY_C: window_.setCursorCaptured(!window_.cursorCaptured()); break;
        case GLFW_KEY_HOME:
            play_.reset();
            camera_.reset(poseOf(*loaded_.scene));
            break;
        default: break;
        }
    }
}

viewer::FlyInput Viewer::flyInput(const ImGuiIO& io, glm::vec2 cursorDelta) const {
    viewer::FlyInput in;
    const platform::InputState& s = window_.input();
    if (!io.WantCaptureKeyboard) {
        in.forward = s.keys[GLFW_KEY_W];
        in.back = s.keys[GLFW_KEY_S];
        in.left = s.keys[GLFW_KEY_A];
        in.right = s.keys[GLFW_KEY_D];
        in.up = s.keys[GLFW_KEY_E] || s.keys[GLFW_KEY_SPACE];
        in.down = s.keys[GLFW_KEY_Q] || s.keys[GLFW_KEY_LEFT_CONTROL];
        in.fast = s.keys[GLFW_KEY_LEFT_SHIFT] || s.keys[GLFW_KEY_RIGHT_SHIFT];
    }
    // A captured cursor belongs to the camera; otherwise the GUI gets first say.
    const bool mouseFree = window_.cursorCaptured() || !io.WantCaptureMouse;
    in.looking = mouseFree && (s.mouseRight || window_.cursorCaptured());
    in.lookDeltaPixels = cursorDelta;
    return in;
}

int Viewer::run() {
    glm::dvec2 lastCursor = window_.input().cursor;
    auto last = std::chrono::steady_clock::now();
    pose_ = play_ ? play_->sample(0) : camera_.pose();
    const glm::ivec2 start = window_.framebufferSize();
    std::cout << "conifer view: " << start.x << "x" << start.y << " on " << window_.info().renderer << ", "
              << loaded_.renderer->world().instances.size() << " trees; F1 panel, Esc quits" << std::endl;
    int frame = 0;
    while (!window_.shouldClose() && (o_.frames == 0 || frame < o_.frames)) {
        window_.pollEvents();
        const glm::ivec2 size = window_.framebufferSize();
        if (size.x == 0 || size.y == 0) { // minimised: no GL work, no busy loop
            window_.waitEvents(0.1);
            last = std::chrono::steady_clock::now();
            continue;
        }
        const auto now = std::chrono::steady_clock::now();
        const float wallDt = std::chrono::duration<float>(now - last).count();
        last = now;
        // Clocks in double: a fixed step of 0.2 s gives keyframe times of exactly 0.2 k.
        const double dtSeconds = o_.fixedDt > 0 ? o_.fixedDt : static_cast<double>(wallDt);
        const float dt = static_cast<float>(dtSeconds);
        clock_ += dtSeconds;

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        const ImGuiIO& io = ImGui::GetIO();
        std::vector<int> keys = window_.takePressedKeys();
        const glm::dvec2 cursor = window_.input().cursor;
        const glm::vec2 cursorDelta(cursor - lastCursor);
        lastCursor = cursor;
        viewer::FlyInput in = flyInput(io, cursorDelta);
        const double scroll = window_.takeScroll();
        if (!io.WantCaptureMouse) in.scrollSteps = scroll;
        if (script_) { // scripted input replaces the devices'
            bool first = false;
            const viewer::ScriptStep* step = script_->stepAt(frame, first);
            if (!step) break; // the script is over
            in = step->input;
            if (!first) in.scrollSteps = 0;
            if (first)
                for (const std::string& k : step->press) keys.push_back(glfwKeyOf(k));
            if (first && step->rebuild) {
                if (step->rebuildTrees >= 0) treeCount_ = step->rebuildTrees;
                if (step->rebuildSeed >= 0) seed_ = static_cast<int>(step->rebuildSeed);
                rebuildForest();
            }
        }
        handleKeys(io, keys);

        if (play_) {
            pose_ = play_->sample(playTime_);
            playTime_ += dtSeconds;
            if (playTime_ > play_->durationSeconds()) {
                if (o_.loop) {
                    playTime_ = std::fmod(playTime_, std::max(play_->durationSeconds(), 1e-3));
                } else if (o_.frames == 0) { // hand over to flying from where the path ends
                    camera_.reset(play_->sample(play_->durationSeconds()));
                    play_.reset();
                    message("playback finished");
                }
            }
        } else {
            camera_.update(in, dt);
            pose_ = camera_.pose();
        }
        recorder_.add(clock_, pose_);
        if (showPanel_) drawPanel();
        ImGui::Render();

        applyBudget(wallDt * 1000.0f); // the last frame's time sets this frame's LOD scale
        target_.resize(size.x, size.y);
        loaded_.renderer->render(cameraViewOf(*loaded_.scene, pose_), target_);
        if (budget_.active() && budget_.settled() &&
            (budget_.scale() != budgetMeasuredScale_ || loaded_.renderer->crownResolution() != budgetMeasuredResolution_))
            measureBudgetError();
        const render::FrameStats& st = loaded_.renderer->stats();
        frameMs_.push(wallDt * 1000.0f);
        cpuMs_.push(static_cast<float>(st.cpuMs));
        gpuMs_.push(static_cast<float>(st.gpuMs));

        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, size.x, size.y);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
        glUseProgram(present_.id());
        glBindTextureUnit(0, target_.colorTexture());
        glBindVertexArray(emptyVao_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        ++frame;
        const bool lastFrame = (o_.frames != 0 && frame == o_.frames) ||
                               (script_ && o_.frames == 0 && frame == script_->totalFrames());
        if (lastFrame && !o_.windowShotAtEnd.empty()) windowShot(o_.windowShotAtEnd);
        window_.swapBuffers();
    }
    // The viewer's own statistics, for measurements from a script (docs/viewer.md).
    std::printf("conifer view: %d frames, frame p50 %.1f ms (%.2f fps), p95 %.1f ms; renderer CPU p50 %.1f ms; "
                "LOD scale %.2f, crown resolution %.3g\n", frame, frameMs_.percentile(50),
                1000.0 / std::max(frameMs_.percentile(50), 1e-3f), frameMs_.percentile(95), cpuMs_.percentile(50),
                loaded_.renderer->lodScale(), loaded_.renderer->crownResolution());
    std::fflush(stdout);
    if (recorder_.recording()) toggleRecording(); // closing while recording keeps the path
    const bool shotOk = o_.screenshotAtEnd.empty() || screenshot(o_.screenshotAtEnd);
    for (const std::string& e : window_.takeErrors()) std::cerr << "conifer: warning: " << e << "\n";
    if (!shotOk) throw InputError(o_.screenshotAtEnd, error_);
    return 0;
}

// ---- The panel ---------------------------------------------------------------------------

void Viewer::drawPanel() {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.85f);
    ImGui::Begin("conifer (F1 hides)");
    if (!error_.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
        ImGui::TextWrapped("%s", error_.c_str());
        ImGui::PopStyleColor();
        if (ImGui::SmallButton("dismiss")) error_.clear();
    }
    if (!status_.empty()) ImGui::TextWrapped("%s", status_.c_str());
    drawStatistics();
    drawCameraControls();
    drawLightControls();
    drawMaterialControls();
    drawForestControls();
    drawLodControls();
    drawSceneControls();
    ImGui::End();
}

void Viewer::drawStatistics() {
    if (!ImGui::CollapsingHeader("Statistics", ImGuiTreeNodeFlags_DefaultOpen)) return;
    const render::FrameStats& s = loaded_.renderer->stats();
    auto row = [](const char* label, const viewer::FrameTimeHistory& h) {
        ImGui::Text("%-9s p50 %6.2f  p95 %6.2f ms", label, h.percentile(50), h.percentile(95));
    };
    row("frame", frameMs_);
    row("CPU", cpuMs_);
    if (gpuMs_.size() > 0) row("GPU", gpuMs_);
    else ImGui::TextDisabled("GPU       no timer queries");
    drawFrameTimeGraph();
    ImGui::Text("draw calls %zu (trees %zu)", s.drawCalls, s.treeDrawCalls);
    ImGui::Text("trees %zu  needles %zu  segments %zu", s.trees, s.needlesDrawn, s.segmentsDrawn);
    ImGui::Text("triangles: terrain %zu  trees %zu", s.terrainTriangles, s.treeTriangles);
    ImGui::Text("GPU memory: geometry %.1f MB, instances %.1f kB", s.geometryBytes / 1e6, s.instanceBytes / 1e3);
    ImGui::Text("window %dx%d", target_.width(), target_.height());
}

// The last 300 frames: wall frame time (grey), renderer CPU (orange), GPU (green), on a
// common scale from 0 to the largest value shown.
void Viewer::drawFrameTimeGraph() {
    const std::vector<float> series[3] = {frameMs_.ordered(), cpuMs_.ordered(), gpuMs_.ordered()};
    const ImU32 colours[3] = {IM_COL32(170, 170, 170, 255), IM_COL32(240, 150, 60, 255), IM_COL32(90, 220, 110, 255)};
    float top = 1.0f;
    for (const auto& v : series)
        for (float x : v) top = std::max(top, x);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(50.0f, ImGui::GetContentRegionAvail().x), 60.0f);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(20, 25, 35, 220));
    const float capacity = static_cast<float>(frameMs_.capacity());
    for (int s = 0; s < 3; ++s) {
        const std::vector<float>& v = series[s];
        std::vector<ImVec2> points;
        points.reserve(v.size());
        for (std::size_t i = 0; i < v.size(); ++i)
            points.emplace_back(origin.x + size.x * static_cast<float>(i) / (capacity - 1),
                                origin.y + size.y * (1.0f - v[i] / (top * 1.05f)));
        if (points.size() >= 2) draw->AddPolyline(points.data(), static_cast<int>(points.size()), colours[s], 0, 1.5f);
    }
    ImGui::Dummy(size);
    ImGui::TextDisabled("0..%.0f ms: frame grey, CPU orange, GPU green", top * 1.05f);
}

void Viewer::drawCameraControls() {
    if (!ImGui::CollapsingHeader("Camera")) return;
    ImGui::Text("eye %.1f %.1f %.1f  fov %.0f", pose_.eye.x, pose_.eye.y, pose_.eye.z, pose_.fovYDegrees);
    float speed = camera_.speedWorldPerSecond();
    if (ImGui::SliderFloat("speed m/s", &speed, camera_.settings().minSpeedWorld, camera_.settings().maxSpeedWorld,
                           "%.2f", ImGuiSliderFlags_Logarithmic))
        camera_.setSpeed(speed);
    ImGui::TextDisabled("WASD move, Q/E down/up, right mouse or C: look,\nwheel: speed, Shift: x4, Home: "
                        "scene camera,\nP: record path, F12: screenshot, R: reload");
    if (play_) {
        ImGui::Text("playing %.2f / %.2f s", playTime_, play_->durationSeconds());
        if (ImGui::Button("stop playback")) {
            camera_.reset(pose_);
            play_.reset();
        }
    }
    if (ImGui::Button(recorder_.recording() ? "stop recording (P)" : "record path (P)")) toggleRecording();
    if (recorder_.recording()) {
        ImGui::SameLine();
        ImGui::Text("%zu keyframes", recorder_.size());
    }
    ImGui::SameLine();
    if (ImGui::Button("screenshot (F12)")) screenshot(timestampName("conifer_", ".png"));
}

void Viewer::drawLightControls() {
    // Lights are read by the renderer every frame: edits apply at once, no rebuild.
    if (!ImGui::CollapsingHeader("Lights")) return;
    scene::Lights& lights = loaded_.scene->lights;
    for (std::size_t i = 0; i < lights.suns.size(); ++i) {
        ImGui::PushID(static_cast<int>(i));
        scene::SunLight& sun = lights.suns[i];
        ImGui::Text("sun %zu", i + 1);
        // Direction as azimuth (from +X towards +Z) and elevation above the horizon.
        const glm::vec3 d = sun.dirToLight;
        float azimuth = std::atan2(d.z, d.x) * 57.29578f;
        float elevation = std::asin(std::clamp(d.y, -1.0f, 1.0f)) * 57.29578f;
        bool changed = ImGui::SliderFloat("azimuth", &azimuth, -180, 180, "%.0f deg");
        changed |= ImGui::SliderFloat("elevation", &elevation, -10, 90, "%.0f deg");
        if (changed) {
            const float a = azimuth / 57.29578f, e = elevation / 57.29578f;
            sun.dirToLight = {std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a)};
        }
        ImGui::ColorEdit3("colour", &sun.color.x);
        ImGui::SliderFloat("intensity", &sun.intensity, 0, 10);
        // Shadows on or off switch the shader variants: the renderer rebuilds its passes on
        // the next frame (render::FrameRenderer::ensureVariant); the sun map follows the sun.
        ImGui::Checkbox("shadows", &sun.shadows.enabled);
        if (sun.shadows.enabled) {
            ImGui::SameLine();
            int r = sun.shadows.resolution;
            if (ImGui::InputInt("map texels", &r, 256, 1024, ImGuiInputTextFlags_EnterReturnsTrue))
                sun.shadows.resolution = std::clamp(r, 64, 8192);
        }
        if (lights.suns.size() > 1 && ImGui::SmallButton("remove this sun")) {
            lights.suns.erase(lights.suns.begin() + static_cast<std::ptrdiff_t>(i));
            ImGui::PopID();
            break;
        }
        ImGui::PopID();
    }
    if (lights.suns.size() < 2 && ImGui::Button("add a second sun")) {
        scene::SunLight second;
        second.dirToLight = glm::normalize(glm::vec3(-0.6f, 0.35f, -0.5f));
        second.color = {0.6f, 0.7f, 1.0f};
        second.intensity = 0.8f;
        lights.suns.push_back(second);
    }
    ImGui::ColorEdit3("sky ambient", &lights.skyColor.x);
    ImGui::SliderFloat("sky intensity", &lights.skyIntensity, 0, 3);
    // Sky occlusion through the crowns (render/sky_occlusion.hpp): a shader variant too; its
    // grids are built (or read from the cache) the first time it is switched on.
    ImGui::Checkbox("sky occlusion", &lights.skyOcclusion);
    scene::Atmosphere& atmosphere = loaded_.scene->atmosphere;
    ImGui::Checkbox("atmosphere", &atmosphere.enabled);
    if (atmosphere.enabled) {
        float density = static_cast<float>(atmosphere.densityPerWorld);
        float falloff = static_cast<float>(atmosphere.heightFalloffPerWorld);
        if (ImGui::SliderFloat("density 1/m", &density, 1e-5f, 0.05f, "%.5f", ImGuiSliderFlags_Logarithmic))
            atmosphere.densityPerWorld = density;
        if (ImGui::SliderFloat("height falloff 1/m", &falloff, 0.0f, 0.1f, "%.4f"))
            atmosphere.heightFalloffPerWorld = falloff;
        ImGui::ColorEdit3("fog colour", &atmosphere.color.x);
    }
    // Saving writes the lights and the atmosphere into the scene file, every other key kept.
    if (loaded_.scene->file != "<default>" && ImGui::Button("save lights to the scene file")) saveLights();
}

void Viewer::saveLights() {
    const std::string file = loaded_.scene->file;
    try {
        std::ifstream in(file, std::ios::binary);
        if (!in) throw InputError(file, "cannot read the scene file");
        std::ostringstream text;
        text << in.rdbuf();
        const std::string saved = scene::sceneJsonWithLights(text.str(), file, *loaded_.scene);
        scene::parseScene(saved, file, fs::path(file).parent_path()); // what R will load back
        const std::string temporary = file + ".saving";
        {
            std::ofstream out(temporary, std::ios::binary);
            out << saved;
            if (!out) throw InputError(temporary, "cannot write");
        }
        fs::rename(temporary, file);
        message("lights and atmosphere saved to " + file);
    } catch (const std::exception& e) {
        error_ = "save failed: " + std::string(e.what());
    }
}

void Viewer::drawMaterialControls() {
    if (!ImGui::CollapsingHeader("Needle material")) return;
    scene::Scene& s = *loaded_.scene;
    for (std::size_t i = 0; i < s.prototypes.size(); ++i) {
        ImGui::PushID(static_cast<int>(i));
        scene::Material& m = s.prototypes[i].needle;
        ImGui::Text("%s", s.prototypes[i].name.c_str());
        ImGui::ColorEdit3("diffuse", &m.diffuse.x);
        ImGui::ColorEdit3("specular", &m.specular.x);
        ImGui::SliderFloat("shininess", &m.shininess, 1, 200, "%.0f", ImGuiSliderFlags_Logarithmic);
        ImGui::PopID();
    }
    // The tree pass uploads materials with the prototypes: apply rebuilds the renderer from
    // a copy of the current world (no re-derivation, no re-placement).
    if (ImGui::Button("apply material")) {
        world::World w = loaded_.renderer->world();
        for (std::size_t i = 0; i < s.prototypes.size() && i < w.prototypes.size(); ++i)
            w.prototypes[i].needle = s.prototypes[i].needle;
        rebuild(s, std::move(w), "material applied");
    }
}

void Viewer::drawForestControls() {
    if (!ImGui::CollapsingHeader("Forest")) return;
    const scene::Scene& s = *loaded_.scene;
    ImGui::InputInt("random trees", &treeCount_, 1, 50);
    treeCount_ = std::max(treeCount_, 0);
    ImGui::InputInt("seed", &seed_);
    seed_ = std::max(seed_, 0);
    for (std::size_t i = 0; i < s.prototypes.size(); ++i) {
        ImGui::PushID(static_cast<int>(i));
        const int current = grammarIndex_[i];
        const std::string preview = current >= 0 ? grammars_[static_cast<std::size_t>(current)].filename().string()
                                                 : s.prototypes[i].grammar.filename().string();
        if (ImGui::BeginCombo((s.prototypes[i].name + " grammar").c_str(), preview.c_str())) {
            for (std::size_t g = 0; g < grammars_.size(); ++g)
                if (ImGui::Selectable(grammars_[g].filename().string().c_str(), current == static_cast<int>(g)))
                    grammarIndex_[i] = static_cast<int>(g);
            ImGui::EndCombo();
        }
        ImGui::PopID();
    }
    ImGui::Text("%zu trees placed (%lld requested)", loaded_.renderer->world().instances.size(),
                static_cast<long long>(loaded_.renderer->world().treesRequested));
    if (ImGui::Button("rebuild forest")) rebuildForest();
}

void Viewer::rebuildForest() {
    scene::Scene next = *loaded_.scene; // a new Scene copy and a new FrameRenderer
    next.forest.count = treeCount_;
    next.seed = static_cast<std::uint64_t>(seed_);
    for (std::size_t i = 0; i < next.prototypes.size(); ++i)
        if (grammarIndex_[i] >= 0) next.prototypes[i].grammar = grammars_[static_cast<std::size_t>(grammarIndex_[i])];
    rebuild(std::move(next), std::nullopt, "forest rebuilt");
}

void Viewer::drawLodControls() {
    // Level of detail (seed §4: needle -> needle cone -> twig): the renderer takes new
    // settings per frame (FrameRenderer::setLod); they are kept in the scene too, so that a
    // rebuild or a screenshot uses them.
    if (!ImGui::CollapsingHeader("Level of detail", ImGuiTreeNodeFlags_DefaultOpen)) return;
    scene::LodSettings lod = loaded_.renderer->lod();
    bool changed = false;
    static const char* kLevels[] = {"auto", "0", "1", "2", "3", "4"};
    int current = 0;
    for (int i = 0; i < 6; ++i)
        if (lod.level == kLevels[i]) current = i;
    if (ImGui::Combo("level", &current, kLevels, 6)) {
        lod.level = kLevels[current];
        changed = true;
    }
    // lim1 / lim2: the eye distances (metres) of the level changes, see render/lod.hpp;
    // 0 = the renderer's rule from the primitives' projected size.
    float lim1 = static_cast<float>(lod.lim1World), lim2 = static_cast<float>(lod.lim2World);
    changed |= ImGui::DragFloat("lim1 m (0 auto)", &lim1, 0.5f, 0.0f, 1e5f, "%.1f");
    changed |= ImGui::DragFloat("lim2 m (0 auto)", &lim2, 0.5f, 0.0f, 1e5f, "%.1f");
    float lim3 = static_cast<float>(lod.lim3World);
    changed |= ImGui::DragFloat("lim3 m (0 auto)", &lim3, 0.5f, 0.0f, 1e5f, "%.1f");
    float fade = static_cast<float>(lod.fadeBand);
    changed |= ImGui::SliderFloat("fade band", &fade, 0.0f, 1.0f, "%.2f");
    // Frame budget: scales the limits so the frame fits; screenshots stay at full quality.
    float budget = static_cast<float>(budget_.budgetMs());
    if (ImGui::DragFloat("frame budget ms (0 off)", &budget, 1.0f, 0.0f, 2000.0f, "%.0f")) {
        budget_.setBudget(std::max(0.0f, budget));
        budgetMeasuredScale_ = budget_.active() ? -1 : 1; // measure again once settled
        budgetMeasuredResolution_ = -1;
        if (!budget_.active()) budgetError_.clear();
    }
    if (budget_.active()) {
        ImGui::Text("budget: LOD limits x%.2f, crowns at %.3g of the resolution%s", budget_.scale(),
                    loaded_.renderer->crownResolution(), budget_.settled() ? "" : " (adjusting)");
        if (!budgetError_.empty()) ImGui::TextWrapped("%s", budgetError_.c_str());
    }
    if (changed) {
        lod.lim1World = std::max(0.0f, lim1);
        lod.lim2World = std::max(0.0f, lim2);
        // The scene file's rule: lim2 not below lim1 when both are given.
        if (lod.lim1World > 0 && lod.lim2World > 0 && lod.lim2World < lod.lim1World) lod.lim2World = lod.lim1World;
        lod.lim3World = std::max({0.0f, lim3, lim3 > 0 ? static_cast<float>(std::max(lod.lim1World, lod.lim2World)) : 0.0f});
        lod.fadeBand = std::clamp(static_cast<double>(fade), 0.0, 1.0);
        try {
            loaded_.renderer->setLod(lod);
            loaded_.scene->lod = lod;
        } catch (const InputError& e) {
            error_ = e.what();
        }
    }
    const render::FrameStats& st = loaded_.renderer->stats();
    ImGui::Text("in use: lim1 %.1f m  lim2 %.1f m  lim3 %.1f m", st.lim1World, st.lim2World, st.lim3World);
    ImGui::Text("trees per level  0: %zu  1: %zu  2: %zu  3: %zu  4: %zu", st.treesPerLevel[0], st.treesPerLevel[1],
                st.treesPerLevel[2], st.treesPerLevel[3], st.treesPerLevel[4]);
    ImGui::Text("fading %zu  culled %zu", st.treesFading, st.treesCulled);
    ImGui::Text("proxies %zu (needle strips %zu, cones %zu, twigs %zu, wood %zu)", st.proxiesDrawn, st.needleStrips,
                st.conePoints, st.twigStrips, st.woodStrips);
    ImGui::Text("crossing the frustum %zu: twig clusters culled %zu of %zu (%zu proxies)", st.treesCrossing,
                st.clustersCulled, st.clustersTested, st.proxiesCulled);
}

void Viewer::drawSceneControls() {
    if (!ImGui::CollapsingHeader("Scene")) return;
    ImGui::TextWrapped("%s", loaded_.scene->file.c_str());
    ImGui::Text("hash %s", loaded_.scene->contentHash.c_str());
    if (ImGui::Button("reload (R)")) reloadScene();
    ImGui::TextDisabled("%s", window_.info().renderer.c_str());
}

int runView(const ViewOptions& o) {
    if (const std::string why = platform::whyNoDisplay(); !why.empty()) {
        throw GlUnavailable(why + ". `conifer view` needs a display; render headless instead, e.g. "
                                  "`conifer render " + (o.scene.empty() ? std::string("SCENE") : o.scene) + " -o out.png`");
    }
    // Every input a user can get wrong is read before the window opens.
    if (!o.size.empty()) parseSize("--size", o.size);
    if (!(o.fixedDt >= 0 && o.fixedDt <= 10)) throw InputError("--fixed-dt", "must be in [0, 10] seconds");
    if (o.frames < 0) throw InputError("--frames", "must be 0 (until closed) or more");
    if (!(o.budgetMs >= 0 && o.budgetMs <= 60000)) throw InputError("--budget-ms", "must be in [0, 60000] ms (0: off)");
    if (o.crownResolution != -1) render::FrameRenderer::checkCrownResolution(o.crownResolution, "--crown-resolution");
    for (const std::string* f : {&o.screenshotAtEnd, &o.windowShotAtEnd}) {
        if (f->empty()) continue;
        if (fs::path(*f).extension() != ".png") throw InputError(*f, "screenshots are .png");
        const fs::path dir = fs::path(*f).parent_path().empty() ? fs::path(".") : fs::path(*f).parent_path();
        if (!fs::is_directory(dir)) throw InputError(*f, "directory '" + dir.string() + "' does not exist");
    }
    if (!o.windowShotAtEnd.empty() && o.frames == 0 && o.script.empty())
        throw InputError("--window-shot-at-end", "needs --frames N or --script");
    std::optional<viewer::CameraPath> play;
    if (!o.play.empty()) play = viewer::loadCameraPath(o.play);
    std::optional<viewer::InputScript> script;
    if (!o.script.empty()) script = viewer::loadInputScript(o.script);
    if (play && script) throw InputError("--script", "cannot be combined with --play");
    scene::Scene scene = o.scene.empty() ? scene::loadDefaultScene() : scene::loadScene(o.scene);
    if (!o.level.empty()) {
        render::parseLodLevel(o.level, "--level"); // auto, 0..3; InputError otherwise
        scene.lod.level = o.level;
    }
    if (o.crownResolution != -1) scene.lod.crownResolution = o.crownResolution;
    Viewer v(o, std::move(scene), std::move(play), std::move(script));
    return v.run();
}

} // namespace

void addViewCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<ViewOptions>();
    CLI::App* cmd = app.add_subcommand("view", "Fly through a scene in a window (needs a display)");
    cmd->add_option("scene", o->scene, "Scene file (JSON); default: assets/scenes/default.json");
    cmd->add_option("--vsync", o->vsync, "Synchronise with the display: on or off (off for measurements)")
        ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
    cmd->add_option("--frames", o->frames, "Quit after this many frames (0: run until closed)");
    cmd->add_option("--size", o->size, "Window size WxH (default: the scene's image size)");
    cmd->add_option("--play", o->play, "Replay a camera path (JSON, as recorded with P)");
    cmd->add_flag("--loop", o->loop, "Repeat the --play path");
    cmd->add_option("--script", o->script, "Drive the window with scripted input (JSON; see docs/viewer.md)");
    cmd->add_option("--fixed-dt", o->fixedDt, "Advance time by this many seconds per frame (0: wall clock)");
    cmd->add_option("--record-to", o->recordTo, "Where P writes the camera path (default: camera_path_<time>.json)");
    cmd->add_option("--screenshot-at-end", o->screenshotAtEnd,
                    "On exit, write a PNG of the last camera through the capture path of `render`");
    cmd->add_option("--window-shot-at-end", o->windowShotAtEnd,
                    "At the last of --frames, write the window as shown (panel included) to a PNG");
    cmd->add_option("--level", o->level, "Level of detail: auto or 0..3 (overrides the scene's lod.level)");
    cmd->add_flag("--no-panel", o->noPanel, "Start with the panel hidden (F1 toggles it)");
    cmd->add_option("--budget-ms", o->budgetMs,
                    "Frame budget: scale the LOD limits down, then level 4's crowns' resolution, until a frame takes "
                    "at most this long, printing the image error it costs (0: off, full quality every frame; "
                    "screenshots are always at full quality)")
        ->capture_default_str();
    cmd->add_option("--crown-resolution", o->crownResolution,
                    "Level 4's crowns at this fraction of the window's resolution per axis, 0.0625..1 (default: the "
                    "scene's lod.crown_resolution, 1); with a budget, the most it uses");
    cmd->callback([&action, o] { action = [o] { return runView(*o); }; });
}

} // namespace conifer::app
