#pragma once
// Move-only RAII owners for GL objects (after Magnum): copy deleted, move noexcept, the
// destructor deletes, and a default-constructed handle is the explicit empty state.
// Requires a current context for construction and destruction.
#include <glad/gl.h>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace conifer::gl {

template <class Traits> class Handle {
public:
    Handle() = default;
    // Takes ownership of an existing name.
    explicit Handle(GLuint id) noexcept : id_(id) {}
    static Handle create() { return Handle(Traits::create()); }
    ~Handle() { reset(); }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, 0);
        }
        return *this;
    }
    GLuint id() const noexcept { return id_; }
    explicit operator bool() const noexcept { return id_ != 0; }
    void reset() noexcept {
        if (id_ != 0) Traits::destroy(id_);
        id_ = 0;
    }

private:
    GLuint id_ = 0;
};

struct BufferTraits {
    static GLuint create() { GLuint id = 0; glCreateBuffers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteBuffers(1, &id); }
};
struct VertexArrayTraits {
    static GLuint create() { GLuint id = 0; glCreateVertexArrays(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};
struct FramebufferTraits {
    static GLuint create() { GLuint id = 0; glCreateFramebuffers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};
struct RenderbufferTraits {
    static GLuint create() { GLuint id = 0; glCreateRenderbuffers(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteRenderbuffers(1, &id); }
};
struct ProgramTraits {
    static GLuint create() { return glCreateProgram(); }
    static void destroy(GLuint id) { glDeleteProgram(id); }
};
struct ShaderTraits {
    static GLuint create() { return 0; } // shaders are created with a stage: see makeShader
    static void destroy(GLuint id) { glDeleteShader(id); }
};
struct Texture2DTraits {
    static GLuint create() { GLuint id = 0; glCreateTextures(GL_TEXTURE_2D, 1, &id); return id; }
    static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct Texture2DArrayTraits {
    static GLuint create() { GLuint id = 0; glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id); return id; }
    static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct Texture3DTraits {
    static GLuint create() { GLuint id = 0; glCreateTextures(GL_TEXTURE_3D, 1, &id); return id; }
    static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
template <GLenum Target> struct QueryTraits {
    // glGenQueries, not glCreateQueries: llvmpipe rejects glCreateQueries for
    // GL_FRAGMENT_SHADER_INVOCATIONS_ARB with GL_INVALID_ENUM (the name gets its target at
    // its first glBeginQuery / glQueryCounter).
    static GLuint create() { GLuint id = 0; glGenQueries(1, &id); return id; }
    static void destroy(GLuint id) { glDeleteQueries(1, &id); }
};

using Buffer = Handle<BufferTraits>;
using VertexArray = Handle<VertexArrayTraits>;
using Framebuffer = Handle<FramebufferTraits>;
using Renderbuffer = Handle<RenderbufferTraits>;
using Program = Handle<ProgramTraits>;
using Shader = Handle<ShaderTraits>;
using Texture2D = Handle<Texture2DTraits>;
using Texture2DArray = Handle<Texture2DArrayTraits>;
using Texture3D = Handle<Texture3DTraits>;
using TimerQuery = Handle<QueryTraits<GL_TIME_ELAPSED>>;
using TimestampQuery = Handle<QueryTraits<GL_TIMESTAMP>>;
using FragmentQuery = Handle<QueryTraits<GL_FRAGMENT_SHADER_INVOCATIONS_ARB>>;

// An immutable buffer holding `items`, its size added to `bytes`. An empty vector still gets
// one element's storage: a zero-sized store is a GL error.
template <class T> Buffer staticBuffer(const std::vector<T>& items, std::int64_t& bytes) {
    Buffer b = Buffer::create();
    const auto size = static_cast<GLsizeiptr>(std::max<std::size_t>(items.size(), 1) * sizeof(T));
    glNamedBufferStorage(b.id(), size, items.empty() ? nullptr : items.data(), 0);
    bytes += static_cast<std::int64_t>(items.size() * sizeof(T));
    return b;
}

// A buffer of `size` bytes rewritten with glNamedBufferSubData (per-frame data).
inline Buffer dynamicBuffer(GLsizeiptr size) {
    Buffer b = Buffer::create();
    glNamedBufferStorage(b.id(), size, nullptr, GL_DYNAMIC_STORAGE_BIT);
    return b;
}

} // namespace conifer::gl
