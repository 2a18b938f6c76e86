// grasplab scene shader: Lambert key light with a PCF shadow map (2×2 bilinear taps), ambient
// fill, flat per-face normals, and a procedural grid on the ground plane.
// World space is z-up; vertices arrive already in world coordinates.

struct Globals {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    // xyz: direction the light travels (world), w: unused
    light_dir: vec4<f32>,
    // x: ambient, y: shadow map texel size, z: grid spacing, w: shadows on (1) / off (0)
    params: vec4<f32>,
    // camera position (world), w unused
    eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

// Flat shading: the face normal comes from screen-space derivatives of the
// world position, so meshes are drawn indexed with shared vertices.
struct VIn {
    @location(0) pos: vec3<f32>,
    // rgb colour; a = 1 for bodies, 0 for the ground (gets the grid), 2 for unlit overlays
    @location(2) color: vec4<f32>,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var o: VOut;
    o.clip = g.view_proj * vec4<f32>(v.pos, 1.0);
    o.world = v.pos;
    o.color = v.color;
    return o;
}

fn shadow_visibility(world: vec3<f32>, n: vec3<f32>) -> f32 {
    if (g.params.w < 0.5) {
        return 1.0;
    }
    let lp = g.light_view_proj * vec4<f32>(world + n * 0.02, 1.0);
    let uv = vec2<f32>(lp.x * 0.5 + 0.5, -lp.y * 0.5 + 0.5);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || lp.z > 1.0) {
        return 1.0;
    }
    // 2×2 taps of a bilinear comparison sampler: a 3×3-texel soft edge.
    let texel = g.params.y;
    var vis = 0.0;
    for (var k = 0; k < 4; k = k + 1) {
        let o = vec2<f32>(f32(k % 2) - 0.5, f32(k / 2) - 0.5) * texel;
        vis = vis + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + o, lp.z - 0.002);
    }
    return vis / 4.0;
}

@fragment
fn fs_main(i: VOut) -> @location(0) vec4<f32> {
    // Derivatives first: they must be taken in uniform control flow.
    let face = cross(dpdx(i.world), dpdy(i.world));
    if (i.color.a > 1.5) {
        return vec4<f32>(i.color.rgb, 1.0);
    }
    var n = normalize(face);
    if (dot(n, g.eye.xyz - i.world) < 0.0) {
        n = -n;
    }
    let l = normalize(-g.light_dir.xyz);
    let diffuse = max(dot(n, l), 0.0);
    var base = i.color.rgb;
    if (i.color.a < 0.5) {
        // Ground: a subtle grid every `spacing` units.
        let s = g.params.z;
        let f = abs(fract(i.world.xy / s + 0.5) - 0.5) * s;
        let w = 0.03 * s;
        if (min(f.x, f.y) < w) {
            base = base * 0.88;
        }
    }
    let vis = shadow_visibility(i.world, n);
    let ambient = g.params.x;
    let lit = base * (ambient + (1.0 - ambient) * diffuse * vis);
    return vec4<f32>(lit, 1.0);
}

@vertex
fn vs_shadow(v: VIn) -> @builtin(position) vec4<f32> {
    return g.light_view_proj * vec4<f32>(v.pos, 1.0);
}
