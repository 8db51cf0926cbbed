#include "render/draw_key_sort.hpp"

#include <algorithm>

namespace conifer::render {

namespace {
// Buffer bindings of glsl/lod/gpu_lod.glsl and lod/sort_draws.comp.
constexpr unsigned kSourceBinding = 13; // drawKeys
constexpr unsigned kCounterBinding = 15;
constexpr unsigned kDispatchBinding = 20;
constexpr unsigned kSortedBinding = 27;
constexpr unsigned kTileDigitsBinding = 28;
constexpr unsigned kNextTileDigitsBinding = 29;
constexpr std::uint32_t kRadixBins = 1u << DrawKeySort::kRadixBits;
constexpr GLsizeiptr kDispatchWords = 11;
enum Mode : GLint { Prepare = 0, Count = 1, Scan = 2, Scatter = 3, OneTile = 4 };
} // namespace

DrawKeySort::DrawKeySort(const gl::ShaderLibrary& shaders, std::uint32_t slotCount, int groupBits)
    : slotCount_(slotCount), groupBits_(groupBits) {
    program_ = shaders.program({"lod/sort_draws.comp"});
    const GLuint id = program_.id();
    mode_ = glGetUniformLocation(id, "uMode");
    shift_ = glGetUniformLocation(id, "uShift");
    slotPass_ = glGetUniformLocation(id, "uSlotPass");
    lastDigit_ = glGetUniformLocation(id, "uLastDigit");
    // The sorted bits: the key's 64 above the draw id's 33 - groupBits (lod/gpu_lod.glsl).
    digits_ = (31 + groupBits_ + kRadixBits - 1) / kRadixBits;
    glProgramUniform1i(id, glGetUniformLocation(id, "uDigits"), digits_);
    glProgramUniform1ui(id, glGetUniformLocation(id, "uSlotCount"), slotCount_);
    const std::uint32_t tiles = (slotCount_ + kTileKeys - 1) / kTileKeys;
    auto buffer = [&](GLsizeiptr bytes) {
        bytes_ += bytes;
        return gl::dynamicBuffer(std::max<GLsizeiptr>(bytes, 16));
    };
    sorted_ = buffer(static_cast<GLsizeiptr>(slotCount_) * 8);
    for (gl::Buffer& b : tileDigits_)
        b = buffer(static_cast<GLsizeiptr>(std::max<std::uint32_t>(tiles, 1) * kRadixBins * 4));
    dispatch_ = buffer(kDispatchWords * 4);
}

void DrawKeySort::sort(GLuint slots, GLuint counters) {
    const GLuint id = program_.id();
    glUseProgram(id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kCounterBinding, counters);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kDispatchBinding, dispatch_.id());
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glProgramUniform1i(id, mode_, Prepare);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    const std::uint32_t idBits = static_cast<std::uint32_t>(33 - groupBits_);
    if (oneTile()) {
        // Every digit in one work group (lod/sort_draws.comp oneTile): the slots and sorted_
        // in turn, the result where the tiles' passes leave it (result()).
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSourceBinding, slots);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSortedBinding, sorted_.id());
        glProgramUniform1ui(id, shift_, idBits);
        glProgramUniform1i(id, mode_, OneTile);
        glDispatchCompute(1, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSourceBinding, result(slots));
        return;
    }
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, dispatch_.id());
    const GLuint slotTiles = (slotCount_ + kTileKeys - 1) / kTileKeys;
    // The first digit from the slots into sorted_, then back and forth between the two; each
    // digit's scatter counts the next digit into the other tile-count buffer.
    GLuint source = slots, destination = sorted_.id();
    GLuint digitCounts = tileDigits_[0].id(), nextDigitCounts = tileDigits_[1].id();
    for (int d = 0; d < digits_; ++d) {
        const bool slotPass = d == 0;
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSourceBinding, source);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSortedBinding, destination);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTileDigitsBinding, digitCounts);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kNextTileDigitsBinding, nextDigitCounts);
        glProgramUniform1i(id, lastDigit_, d + 1 == digits_ ? 1 : 0);
        glProgramUniform1ui(id, shift_, idBits + static_cast<std::uint32_t>(kRadixBits * d));
        glProgramUniform1i(id, slotPass_, slotPass ? 1 : 0);
        for (GLint mode : {Count, Scan, Scatter}) {
            if (mode == Count && !slotPass)
                continue; // counted by the previous digit's scatter
            glProgramUniform1i(id, mode_, mode);
            if (mode == Scan)
                glDispatchCompute(1, 1, 1);
            else if (slotPass)
                glDispatchCompute(slotTiles, 1, 1);
            else
                glDispatchComputeIndirect(kPassDispatchOffset);
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        }
        std::swap(source, destination);
        std::swap(digitCounts, nextDigitCounts);
    }
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSourceBinding, result(slots));
}

} // namespace conifer::render
