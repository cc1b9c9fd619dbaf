// How much of the light a slice level spreads stays in the slice plane (techniques/birsm/mod.rs
// `plane_share`, `mean_plane_share`, `LEVEL_SPREAD`; docs/birsm.md "The plane's edges"): a
// level of texel width w spreads light as a quadratic B-spline of width LEVEL_SPREAD · w, and
// what lies beyond the plane [0, 1] is lost (it would have hit the walls there).

// techniques/birsm/mod.rs `LEVEL_SPREAD` (KERNEL_FIT_WIDTH / KERNEL_WIDTH_PER_DISTANCE).
const LEVEL_SPREAD: f32 = 1.1428572;

// The quadratic B-spline's cumulative distribution (unit width, support ±1.5).
fn bspline2_cdf(x: f32) -> f32 {
    let t = clamp(x, -1.5, 1.5);
    if t < -0.5 {
        return (t + 1.5) * (t + 1.5) * (t + 1.5) / 6.0;
    }
    if t < 0.5 {
        return 0.5 + t * (0.75 - t * t / 3.0);
    }
    return 1.0 - (1.5 - t) * (1.5 - t) * (1.5 - t) / 6.0;
}

// The share of a quadratic B-spline of width w centred at x that lies in [0, 1].
fn plane_share(x: f32, w: f32) -> f32 {
    return bspline2_cdf((1.0 - x) / w) - bspline2_cdf(-x / w);
}

// The integral of `bspline2_cdf`.
fn bspline2_cdf_integral(x: f32) -> f32 {
    let y = -abs(x);
    var below = 0.0;
    if y > -0.5 {
        below = 13.0 / 64.0 + y * (0.5 + y * (0.375 - y * y / 12.0));
    } else if y > -1.5 {
        below = (y + 1.5) * (y + 1.5) * (y + 1.5) * (y + 1.5) / 24.0;
    }
    return max(x, 0.0) + below;
}

// `plane_share` averaged over x in [a, b].
fn mean_plane_share(a: f32, b: f32, w: f32) -> f32 {
    return w * (bspline2_cdf_integral((1.0 - a) / w) - bspline2_cdf_integral((1.0 - b) / w)
        + bspline2_cdf_integral(-b / w) - bspline2_cdf_integral(-a / w)) / (b - a);
}

// The share a texel of width w centred at x keeps, as a level of that texel width spreads it.
fn texel_share(x: vec2<f32>, w: f32) -> f32 {
    return plane_share(x.x, LEVEL_SPREAD * w) * plane_share(x.y, LEVEL_SPREAD * w);
}
