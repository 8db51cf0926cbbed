#version 450 core
// A trivial probe: copies its inputs, and their sum; the baseline for timing and the
// evaluator's own test.
#include "lib/probe_io.glsl"
void main() {
    vec4 a = probeInput(0);
    vec4 b = probeInput(1);
    probeOutput0 = a;
    probeOutput1 = a + b;
}
