//! The exact picture of analytic surfaces: a ray through each pixel centre, intersected in
//! f64 with the true sphere or plane (with its object transform), lit with the exact normal by
//! the same model, clamp and 8-bit rounding as the renderer. What every shading mode of a
//! tessellated surface approximates.

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::model::{Lighting, safe_normalize};
use super::{Reference, ReferenceError};
use crate::render::PreparedScene;
use crate::scene::{Geometry, Material, Scene};

/// A surface with a closed-form intersection and normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// Radius 1, centred (the `sphere` shape before its transform).
    Sphere,
    /// 2 x 2 in the xz plane at y = 0, front face +y (the `plane` shape).
    Plane,
}

/// One analytic object as the ray caster sees it.
#[derive(Clone, Debug)]
pub struct AnalyticObject {
    /// The exact shape (a sphere or a plane), in object space.
    pub surface: Surface,
    /// Object to eye space (view * model, f64).
    pub model_view: DMat4,
    /// The constants it is lit with.
    pub material: Material,
}

/// The analytic objects of a scene, in its order; an error names the first object that is
/// not a sphere or a plane, or whose transform is singular (it has no inverse to cast with).
pub fn analytic_objects(
    scene: &Scene,
    prepared: &PreparedScene,
) -> Result<Vec<AnalyticObject>, ReferenceError> {
    prepared
        .objects
        .iter()
        .map(|object| {
            let index = object.index;
            let surface = match &scene.objects[index].geometry {
                Geometry::Sphere { .. } => Surface::Sphere,
                Geometry::Plane => Surface::Plane,
                other => {
                    return Err(ReferenceError::NotAnalytic(format!(
                        "object[{index}] is {}: the exact reference knows only the shapes \
                         \"sphere\" and \"plane\"",
                        match other {
                            Geometry::Mesh(p) => format!("the mesh {}", p.display()),
                            _ => "a cube".to_string(),
                        }
                    )));
                }
            };
            let det = DMat3::from_mat4(object.model_view).determinant();
            if det == 0.0 || !det.is_finite() {
                return Err(ReferenceError::NotAnalytic(format!(
                    "object[{index}]: its transform is singular (a zero scale)"
                )));
            }
            let material = object
                .mesh
                .groups
                .first()
                .map(|g| g.material)
                .unwrap_or_default();
            Ok(AnalyticObject {
                surface,
                model_view: object.model_view,
                material,
            })
        })
        .collect()
}

/// The nearest admissible hit of one object along a ray: its parameter, the eye-space point
/// and the outward unit normal there.
struct Hit {
    t: f64,
    point: DVec3,
    normal: DVec3,
}

/// Roots of a t^2 + 2 b t + c = 0 in increasing order, computed without cancellation.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = b * b - a * c;
    if disc.is_nan() || disc < 0.0 || a == 0.0 {
        return None;
    }
    let q = -(b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (r1, r2) = (q / a, c / q);
    Some((r1.min(r2), r1.max(r2)))
}

/// Casts every pixel of `prepared`'s image against the analytic objects.
pub fn render_exact(prepared: &PreparedScene, objects: &[AnalyticObject]) -> Reference {
    let (w, h) = (prepared.width as usize, prepared.height as usize);
    let inverse_projection = prepared.projection.inverse();
    let lighting = Lighting::of(prepared);
    let ambient_on = prepared.plan.variant.ambient;
    let (near, far) = clip_range(&prepared.projection);
    // Per object: the inverse transform (eye to object) and the normal matrix.
    let prepared_objects: Vec<(DMat4, DMat3)> = objects
        .iter()
        .map(|o| {
            let m3 = DMat3::from_mat4(o.model_view);
            (o.model_view.inverse(), m3.inverse().transpose())
        })
        .collect();
    let mut out = Reference::new(prepared.width, prepared.height, prepared.background);
    for y in 0..h {
        for x in 0..w {
            let ndc_x = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
            let ndc_y = (y as f64 + 0.5) / h as f64 * 2.0 - 1.0;
            let unproject = |depth: f64| {
                let p = inverse_projection * DVec4::new(ndc_x, ndc_y, depth, 1.0);
                p.truncate() / p.w
            };
            // Reverse-Z: depth 1 is the near plane, 0.5 somewhere beyond it.
            let origin = unproject(1.0);
            let dir = unproject(0.5) - origin;
            let mut best: Option<(Hit, usize)> = None;
            for (i, (object, (to_object, normal_matrix))) in
                objects.iter().zip(&prepared_objects).enumerate()
            {
                if let Some(hit) = intersect(
                    object.surface,
                    to_object,
                    normal_matrix,
                    origin,
                    dir,
                    (near, far),
                    prepared.cull_back,
                ) && best.as_ref().is_none_or(|(b, _)| hit.t < b.t)
                {
                    best = Some((hit, i));
                }
            }
            let Some((hit, i)) = best else { continue };
            let material = &objects[i].material;
            let v = safe_normalize(-hit.point, hit.normal);
            let front = hit.normal.dot(-dir) >= 0.0;
            let n = if !front && prepared.options.two_sided {
                -hit.normal
            } else {
                hit.normal
            };
            let shade = lighting.shade(hit.point, n, v, material);
            let constant = if ambient_on {
                prepared.ambient * material.ka + material.ke
            } else {
                DVec3::ZERO
            };
            out.set(x, y, constant + shade.color, shade.specular.max_element());
        }
    }
    out
}

/// Eye-space distances (along -z) of the near and far planes, from the projection: the
/// depths 1 (near) and 0 (far) on the view axis.
fn clip_range(projection: &DMat4) -> (f64, f64) {
    let inverse = projection.inverse();
    let at = |depth: f64| {
        let p = inverse * DVec4::new(0.0, 0.0, depth, 1.0);
        -(p.z / p.w)
    };
    (at(1.0), at(0.0))
}

#[allow(clippy::too_many_arguments)]
fn intersect(
    surface: Surface,
    to_object: &DMat4,
    normal_matrix: &DMat3,
    origin: DVec3,
    dir: DVec3,
    (near, far): (f64, f64),
    cull_back: bool,
) -> Option<Hit> {
    let o = to_object.transform_point3(origin);
    let d = to_object.transform_vector3(dir);
    let candidates: [Option<(f64, DVec3)>; 2] = match surface {
        Surface::Sphere => {
            let (t1, t2) = quadratic(d.dot(d), o.dot(d), o.dot(o) - 1.0)?;
            [Some((t1, o + t1 * d)), Some((t2, o + t2 * d))]
        }
        Surface::Plane => {
            if d.y == 0.0 {
                return None;
            }
            let t = -o.y / d.y;
            let p = o + t * d;
            let inside = p.x.abs() <= 1.0 && p.z.abs() <= 1.0;
            [inside.then_some((t, DVec3::new(p.x, 0.0, p.z))), None]
        }
    };
    for (t, object_point) in candidates.into_iter().flatten() {
        let point = origin + t * dir;
        let distance = -point.z;
        if !(distance >= near && distance <= far) {
            continue;
        }
        let object_normal = match surface {
            Surface::Sphere => object_point,
            Surface::Plane => DVec3::Y,
        };
        let normal = safe_normalize(*normal_matrix * object_normal, DVec3::Z);
        if cull_back && normal.dot(-dir) < 0.0 {
            continue;
        }
        return Some(Hit { t, point, normal });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_are_ordered_and_stable() {
        // (t - 1)(t - 3) = t^2 - 4t + 3: a = 1, b = -2, c = 3.
        assert_eq!(quadratic(1.0, -2.0, 3.0), Some((1.0, 3.0)));
        // Roots 1e-9 and 1e9: the small one keeps its digits.
        let (small, big) = quadratic(1.0, -(1e9 + 1e-9) / 2.0, 1.0).unwrap();
        assert!((small / 1e-9 - 1.0).abs() < 1e-12 && (big / 1e9 - 1.0).abs() < 1e-12);
        assert_eq!(quadratic(1.0, 0.0, 1.0), None);
    }
}
