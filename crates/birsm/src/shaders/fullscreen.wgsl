// Fullscreen triangle: one triangle that covers the viewport, no vertex buffer. Shared by every
// full-screen pass (lighting, composite, the gathers).
//
// Each pass has its own vertex entry point `vs_main`, which reads the pass's parameter block
// (three invocations a draw) and hands it to the fragments as flat varyings; a fragment stage
// that has several functions reading the block copies them into a private variable of the
// block's type. On lavapipe a fragment shader loads a storage buffer lane by lane, even at a
// constant offset: each float read there cost ~3–4 ms per 1280 × 720 pass (DEVELOPERS.md), and
// a flat varying is one value per triangle.

// Clip-space position of vertex `index` (0, 1, 2) of the triangle.
fn fullscreen_clip(index: u32) -> vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
}
