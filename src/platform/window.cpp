#include "platform/window.hpp"

#include "core/error.hpp"

#include <glad/gl.h>
#include <GLFW/glfw3.h>
#include <algorithm>
#include <cstdlib>

#ifdef CONIFER_SANITIZE_BUILD
#include <cstring>
#include <dlfcn.h>
#include <link.h>
#endif

namespace conifer::platform {

std::string whyNoDisplay() {
    const char* x = std::getenv("DISPLAY");
    const char* wl = std::getenv("WAYLAND_DISPLAY");
    if ((!x || !*x) && (!wl || !*wl)) return "no display: neither DISPLAY nor WAYLAND_DISPLAY is set";
    return "";
}

struct WindowCallbacks {
    static Window* self(GLFWwindow* w) { return static_cast<Window*>(glfwGetWindowUserPointer(w)); }
    static void key(GLFWwindow* w, int key, int, int action, int) {
        if (key < 0 || key >= 512) return;
        if (action == GLFW_PRESS) {
            self(w)->input_.keys[key] = true;
            self(w)->pressed_.push_back(key);
        } else if (action == GLFW_RELEASE) {
            self(w)->input_.keys[key] = false;
        }
    }
    static void mouseButton(GLFWwindow* w, int button, int action, int) {
        if (button == GLFW_MOUSE_BUTTON_RIGHT) self(w)->input_.mouseRight = action == GLFW_PRESS;
    }
    static void cursor(GLFWwindow* w, double x, double y) { self(w)->input_.cursor = {x, y}; }
    static void scroll(GLFWwindow* w, double, double dy) { self(w)->input_.scroll += dy; }
    static void focus(GLFWwindow* w, int focused) {
        if (!focused) { // losing focus releases every key: no camera drift
            for (bool& k : self(w)->input_.keys) k = false;
            self(w)->input_.mouseRight = false;
            self(w)->setCursorCaptured(false);
        }
    }
};

namespace {
#ifdef CONIFER_SANITIZE_BUILD
// glfwTerminate unloads the GL driver (swrast_dri.so behind GLX), after which LeakSanitizer
// cannot name the frames of the driver's process-lifetime allocations, and so cannot
// suppress them (tests/sanitizer/lsan.supp). In sanitizer builds only, keep every loaded
// *_dri.so resident: RTLD_NOLOAD takes no new library, RTLD_NODELETE pins the one there.
int pinDriver(struct dl_phdr_info* info, size_t, void*) {
    if (info->dlpi_name && std::strstr(info->dlpi_name, "_dri.so")) {
        dlopen(info->dlpi_name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    }
    return 0;
}
#endif

std::string lastGlfwError() {
    const char* description = nullptr;
    glfwGetError(&description);
    return description ? description : "unknown GLFW error";
}
} // namespace

Window::Window(int width, int height, const std::string& title, bool vsync) {
    if (const std::string why = whyNoDisplay(); !why.empty()) throw GlUnavailable(why);
    if (!glfwInit()) throw GlUnavailable("cannot open a window: " + lastGlfwError());
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
#ifndef NDEBUG
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, GLFW_TRUE);
#endif
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
        const std::string why = lastGlfwError();
        glfwTerminate();
        throw GlUnavailable("cannot open an OpenGL 4.5 core window: " + why);
    }
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, WindowCallbacks::key);
    glfwSetMouseButtonCallback(window_, WindowCallbacks::mouseButton);
    glfwSetCursorPosCallback(window_, WindowCallbacks::cursor);
    glfwSetScrollCallback(window_, WindowCallbacks::scroll);
    glfwSetWindowFocusCallback(window_, WindowCallbacks::focus);
    makeCurrent();
    glfwSwapInterval(vsync ? 1 : 0);
    initialiseGl(reinterpret_cast<void* (*)(const char*)>(glfwGetProcAddress), "glfw", "window");
#ifdef CONIFER_SANITIZE_BUILD
    dl_iterate_phdr(pinDriver, nullptr);
#endif
}

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

void Window::makeCurrent() { glfwMakeContextCurrent(window_); }
bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::swapBuffers() { glfwSwapBuffers(window_); }
void Window::pollEvents() { glfwPollEvents(); }
void Window::waitEvents(double t) { glfwWaitEventsTimeout(t); }
bool Window::focused() const { return glfwGetWindowAttrib(window_, GLFW_FOCUSED); }

glm::ivec2 Window::framebufferSize() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {w, h};
}

void Window::setCursorCaptured(bool captured) {
    glfwSetInputMode(window_, GLFW_CURSOR, captured ? GLFW_CURSOR_DISABLED : GLFW_CURSOR_NORMAL);
    input_.cursorCaptured = captured;
}

std::vector<unsigned char> Window::readBackBufferRgba8(int& width, int& height) const {
    const glm::ivec2 size = framebufferSize();
    width = size.x;
    height = size.y;
    std::vector<unsigned char> rgba(static_cast<std::size_t>(width) * height * 4);
    if (rgba.empty()) return rgba;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    // GL rows are bottom to top.
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(rgba.begin() + y * row, rgba.begin() + (y + 1) * row, rgba.begin() + (height - 1 - y) * row);
    return rgba;
}

double Window::takeScroll() {
    const double s = input_.scroll;
    input_.scroll = 0;
    return s;
}

std::vector<int> Window::takePressedKeys() {
    std::vector<int> out;
    out.swap(pressed_);
    return out;
}

} // namespace conifer::platform
