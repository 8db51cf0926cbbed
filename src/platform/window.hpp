#pragma once
// A desktop window with an OpenGL 4.5 core context (GLFW). Input is exposed as plain
// state so that the camera controller can be tested without a window.
#include "platform/gl_context.hpp"

#include <functional>
#include <glm/vec2.hpp>
#include <string>
#include <vector>

struct GLFWwindow;

namespace conifer::platform {

// Why no window can be opened here (no DISPLAY/WAYLAND_DISPLAY, or GLFW failed), or "".
std::string whyNoDisplay();

struct InputState {
    bool keys[512] = {};      // GLFW key codes
    bool mouseRight = false;
    bool cursorCaptured = false;
    glm::dvec2 cursor{0, 0};
    double scroll = 0;        // accumulated since the last takeScroll()
};

class Window final : public GlContext {
public:
    Window(int width, int height, const std::string& title, bool vsync);
    ~Window() override;
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    void makeCurrent() override;
    bool shouldClose() const;
    void requestClose();
    void swapBuffers();
    void pollEvents();
    void waitEvents(double timeoutSeconds);
    glm::ivec2 framebufferSize() const;
    bool focused() const;
    const InputState& input() const { return input_; }
    double takeScroll();
    GLFWwindow* handle() const { return window_; } // for the ImGui backend only
    // Mouse look without holding a button: the cursor is hidden and unbounded (GLFW
    // "disabled" mode). Focus loss releases it.
    void setCursorCaptured(bool captured);
    bool cursorCaptured() const { return input_.cursorCaptured; }
    // The default framebuffer's back buffer as 8-bit RGBA, rows top to bottom (what the
    // next swapBuffers() shows, GUI included). Call after drawing, before swapping.
    std::vector<unsigned char> readBackBufferRgba8(int& width, int& height) const;
    // Keys pressed since the last call (edge-triggered), GLFW key codes.
    std::vector<int> takePressedKeys();

private:
    GLFWwindow* window_ = nullptr;
    InputState input_;
    std::vector<int> pressed_;
    friend struct WindowCallbacks;
};

} // namespace conifer::platform
