//! The lab's vertex shader, written here in the course's style, and its classic mistakes: for
//! `gouraud check` (tests/check.rs) and `gouraud-view --shader` (tests/viewer_student.rs).
#![allow(dead_code)]

/// The lab's vertex shader as the course writes it: material per vertex, helper functions
/// Ambient / Difus / Especular, the normal matrix as the inverse transpose, the light
/// transformed by `view`.
pub const CORRECT: &str = r#"#version 330 core

in vec3 vertex;
in vec3 normal;

in vec3 matamb;
in vec3 matdiff;
in vec3 matspec;
in float matshin;

uniform mat4 proj;
uniform mat4 view;
uniform mat4 TG;

uniform vec3 llumAmbient;
uniform vec3 posFocus;  // world space
uniform vec3 colorFocus;

out vec3 fcolor;

vec3 Ambient() {
    return llumAmbient * matamb;
}

vec3 Difus(vec3 NormSCO, vec3 L, vec3 colFocus) {
    vec3 colRes = vec3(0);
    if (dot(L, NormSCO) > 0)
        colRes = colFocus * matdiff * dot(L, NormSCO);
    return colRes;
}

vec3 Especular(vec3 NormSCO, vec3 L, vec4 vertSCO, vec3 colFocus) {
    vec3 colRes = vec3(0);
    if ((dot(NormSCO, L) < 0) || (matshin == 0))
        return colRes;
    vec3 R = reflect(-L, NormSCO);
    vec3 V = normalize(-vertSCO.xyz);
    if (dot(R, V) < 0)
        return colRes;
    float shine = pow(max(0.0, dot(R, V)), matshin);
    return matspec * colFocus * shine;
}

void main() {
    vec4 vertSCO = view * TG * vec4(vertex, 1.0);
    mat3 NormalMatrix = inverse(transpose(mat3(view * TG)));
    vec3 NormSCO = normalize(NormalMatrix * normal);
    vec4 posFocusSCO = view * vec4(posFocus, 1.0);
    vec3 L = normalize(posFocusSCO.xyz - vertSCO.xyz);
    fcolor = Ambient() + Difus(NormSCO, L, colorFocus) + Especular(NormSCO, L, vertSCO, colorFocus);
    gl_Position = proj * vertSCO;
}
"#;

/// CORRECT with `from` replaced by `to` (which must be there exactly once).
pub fn mistake(from: &str, to: &str) -> String {
    assert_eq!(CORRECT.matches(from).count(), 1, "{from}");
    CORRECT.replace(from, to)
}

/// CORRECT with a loop that never ends in practice: lavapipe bounds the iterations of a
/// shader's loops (nested `while (true)` finish at once there), so it is one that takes too
/// long, the bound's worth of iterations at every vertex (over a fine sphere, seconds).
pub fn endless_loop() -> String {
    mistake(
        "    gl_Position = proj * vertSCO;\n",
        "    gl_Position = proj * vertSCO;\n    float x = 0.0;\n    while (true) { while (true) \
         { x += sin(x); if (x < -1.0) break; } if (x < -1.0) break; }\n    fcolor += vec3(x * \
         1e-30);\n",
    )
}
