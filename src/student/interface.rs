//! The course's interface (docs/shaders.md): which names a lab shader may declare, as what,
//! with which type, and what each stands for in a scene; and the interface one shader pair
//! declares, read from its declarations.

use super::declarations::{Declaration, Scan, Storage};
use super::{ShaderSource, StudentError};

/// What a name of the course's interface stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// Object-space position (attribute).
    Vertex,
    /// Object-space normal (attribute).
    Normal,
    /// ka, kd, ks, n: attributes (one value per object, as the course's VAOs repeat it per
    /// vertex) or uniforms.
    MatAmb,
    /// kd.
    MatDiff,
    /// ks.
    MatSpec,
    /// n, the Phong exponent.
    MatShin,
    /// The model matrix M.
    Model,
    /// The view matrix V (`View` or `VM`).
    View,
    /// The projection matrix P (`Proj` or `PM`).
    Proj,
    /// I_a.
    Ambient,
    /// The lights' positions in world space.
    LightPosition,
    /// I_f.
    LightColor,
}

/// One role: the names accepted for it, its GLSL type, how it may be declared.
pub struct RoleInfo {
    pub role: Role,
    pub names: &'static [&'static str],
    pub type_name: &'static str,
    pub attribute: bool,
    pub uniform: bool,
    /// What it is, in the lecture's words.
    pub meaning: &'static str,
}

/// The course's interface.
pub const ROLES: [RoleInfo; 12] = [
    RoleInfo {
        role: Role::Vertex,
        names: &["vertex"],
        type_name: "vec3",
        attribute: true,
        uniform: false,
        meaning: "the vertex position in object space",
    },
    RoleInfo {
        role: Role::Normal,
        names: &["normal"],
        type_name: "vec3",
        attribute: true,
        uniform: false,
        meaning: "the vertex normal in object space",
    },
    RoleInfo {
        role: Role::MatAmb,
        names: &["matamb"],
        type_name: "vec3",
        attribute: true,
        uniform: true,
        meaning: "ka, the material's ambient coefficient",
    },
    RoleInfo {
        role: Role::MatDiff,
        names: &["matdiff"],
        type_name: "vec3",
        attribute: true,
        uniform: true,
        meaning: "kd, the material's diffuse coefficient",
    },
    RoleInfo {
        role: Role::MatSpec,
        names: &["matspec"],
        type_name: "vec3",
        attribute: true,
        uniform: true,
        meaning: "ks, the material's specular coefficient",
    },
    RoleInfo {
        role: Role::MatShin,
        names: &["matshin"],
        type_name: "float",
        attribute: true,
        uniform: true,
        meaning: "n, the material's specular exponent",
    },
    RoleInfo {
        role: Role::Model,
        names: &["TG"],
        type_name: "mat4",
        attribute: false,
        uniform: true,
        meaning: "the model transform (TG)",
    },
    RoleInfo {
        role: Role::View,
        names: &["view", "View", "VM"],
        type_name: "mat4",
        attribute: false,
        uniform: true,
        meaning: "the view matrix",
    },
    RoleInfo {
        role: Role::Proj,
        names: &["proj", "Proj", "PM"],
        type_name: "mat4",
        attribute: false,
        uniform: true,
        meaning: "the projection matrix",
    },
    RoleInfo {
        role: Role::Ambient,
        names: &["llumAmbient"],
        type_name: "vec3",
        attribute: false,
        uniform: true,
        meaning: "Ia, the ambient light",
    },
    RoleInfo {
        role: Role::LightPosition,
        names: &["posFocus"],
        type_name: "vec3",
        attribute: false,
        uniform: true,
        meaning: "the light's position in world space",
    },
    RoleInfo {
        role: Role::LightColor,
        names: &["colorFocus"],
        type_name: "vec3",
        attribute: false,
        uniform: true,
        meaning: "If, the light's colour",
    },
];

pub fn role_info(role: Role) -> &'static RoleInfo {
    ROLES.iter().find(|r| r.role == role).expect("every role")
}

fn role_of(name: &str) -> Option<&'static RoleInfo> {
    ROLES.iter().find(|r| r.names.contains(&name))
}

/// The error for `name`, a role of the course's interface, declared as a `type_name`.
fn wrong_type(at: &str, name: &str, info: &RoleInfo, type_name: &str) -> String {
    format!(
        "{at}: `{name}` ({}) is a {} in the course's interface, not a {type_name}",
        info.meaning, info.type_name
    )
}

/// The output the vertex shader must write, as the course names it.
pub const COLOR_OUTPUT: &str = "fcolor";

/// A vertex attribute the shader declares, at the location the rewrite gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct Attribute {
    pub role: Role,
    pub name: String,
    pub location: u32,
}

/// A uniform of the generated block (both stages' loose uniforms, by name).
#[derive(Clone, Debug, PartialEq)]
pub struct UniformMember {
    pub name: String,
    pub type_name: String,
    pub array: Option<u32>,
    /// None: not the course's; left at zero.
    pub role: Option<Role>,
}

/// A vertex shader output (and so a fragment shader input), at its location.
#[derive(Clone, Debug, PartialEq)]
pub struct Varying {
    pub name: String,
    pub type_name: String,
    pub array: Option<u32>,
    pub qualifiers: Vec<String>,
    pub location: u32,
}

/// The interface a shader pair declares.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Interface {
    /// The `in`s of the vertex shader gouraud feeds.
    pub attributes: Vec<Attribute>,
    /// The loose uniforms of both stages, in the order declared.
    pub uniforms: Vec<UniformMember>,
    /// What the vertex shader passes to the fragment shader.
    pub varyings: Vec<Varying>,
    /// Lights the shader can receive: 1 for `uniform vec3 posFocus`, N for `posFocus[N]`,
    /// 0 when it declares no light.
    pub lights: u32,
    /// What the check does with declarations it does not know (printed).
    pub notes: Vec<String>,
}

impl Interface {
    /// The role is declared (as an attribute or a uniform).
    pub fn declares(&self, role: Role) -> bool {
        self.attributes.iter().any(|a| a.role == role)
            || self.uniforms.iter().any(|u| u.role == Some(role))
    }

    /// The attribute playing `role`, if one does.
    pub fn attribute(&self, role: Role) -> Option<&Attribute> {
        self.attributes.iter().find(|a| a.role == role)
    }
}

/// Locations a value of this type takes as a varying.
fn locations_of(type_name: &str, array: Option<u32>) -> u32 {
    let per = match type_name {
        "mat2" | "mat2x2" | "mat2x3" | "mat2x4" => 2,
        "mat3" | "mat3x2" | "mat3x3" | "mat3x4" => 3,
        "mat4" | "mat4x2" | "mat4x3" | "mat4x4" => 4,
        _ => 1,
    };
    per * array.unwrap_or(1).max(1)
}

/// Reads the interface from the vertex shader's declarations and the fragment shader's
/// (None: the default fragment shader, which reads `fcolor` alone). Errors name the file,
/// line and column of the declaration.
pub fn read(
    vertex: (&ShaderSource, &Scan),
    fragment: Option<(&ShaderSource, &Scan)>,
) -> Result<Interface, StudentError> {
    let mut r = Reader::default();
    let (vsrc, vscan) = vertex;
    for d in &vscan.declarations {
        match d.storage {
            Storage::Uniform => r.uniform(vsrc, d),
            Storage::In => r.attribute(vsrc, d),
            Storage::Out => r.varying(d),
        }
    }
    r.check_vertex_outputs(vsrc);
    if let Some((fsrc, fscan)) = fragment {
        r.fragment(fsrc, fscan);
    }
    r.found.lights = r.lights(vsrc);
    if !r.errors.is_empty() {
        return Err(StudentError::Shader(r.errors));
    }
    Ok(r.found)
}

/// The interface as far as it is read, with what is wrong so far (every mistake is reported,
/// not only the first).
#[derive(Default)]
struct Reader {
    errors: Vec<String>,
    found: Interface,
    next_varying: u32,
}

impl Reader {
    /// A loose uniform of either stage: one of the course's (of its type), or another that
    /// stays 0; the stages must agree on a name both declare.
    fn uniform(&mut self, src: &ShaderSource, d: &Declaration) {
        for n in &d.names {
            let at = src.at(n.span.start);
            let role = role_of(&n.name);
            if let Some(info) = role {
                if !info.uniform {
                    self.errors.push(format!(
                        "{at}: `{}` is {}: declare it `in {} {};`",
                        n.name, info.meaning, info.type_name, n.name
                    ));
                    continue;
                }
                if d.type_name != info.type_name {
                    self.errors
                        .push(wrong_type(&at, &n.name, info, &d.type_name));
                    continue;
                }
                let arrays = matches!(info.role, Role::LightPosition | Role::LightColor);
                if n.array.is_some() && !arrays {
                    self.errors
                        .push(format!("{at}: `{}` cannot be an array", n.name));
                    continue;
                }
            } else {
                self.found.notes.push(format!(
                    "{at}: uniform `{}` is not part of the course's interface: it stays 0",
                    n.name
                ));
            }
            if n.initialized {
                self.found.notes.push(format!(
                    "{at}: uniform `{}`: its initializer is dropped (the check sets every \
                     uniform; Vulkan uniform blocks take none)",
                    n.name
                ));
            }
            match self.found.uniforms.iter().find(|u| u.name == n.name) {
                Some(u) if u.type_name != d.type_name || u.array != n.array => {
                    self.errors.push(format!(
                        "{at}: uniform `{}` is declared with another type before",
                        n.name
                    ))
                }
                Some(_) => {}
                None => self.found.uniforms.push(UniformMember {
                    name: n.name.clone(),
                    type_name: d.type_name.clone(),
                    array: n.array,
                    role: role.map(|r| r.role),
                }),
            }
        }
    }

    /// A vertex shader `in`: an attribute of the course's interface, of its type, once; its
    /// location is its place among them.
    fn attribute(&mut self, src: &ShaderSource, d: &Declaration) {
        for n in &d.names {
            let at = src.at(n.span.start);
            let Some(info) = role_of(&n.name).filter(|r| r.attribute) else {
                let known: Vec<&str> = ROLES
                    .iter()
                    .filter(|r| r.attribute)
                    .flat_map(|r| r.names.iter().copied())
                    .collect();
                self.errors.push(format!(
                    "{at}: `in {} {}` is not an attribute of the course's interface ({})",
                    d.type_name,
                    n.name,
                    known.join(", ")
                ));
                continue;
            };
            if d.type_name != info.type_name || n.array.is_some() {
                self.errors
                    .push(wrong_type(&at, &n.name, info, &d.type_name));
                continue;
            }
            if self.found.attributes.iter().any(|a| a.role == info.role) {
                self.errors
                    .push(format!("{at}: `{}` is declared twice", n.name));
                continue;
            }
            self.found.attributes.push(Attribute {
                role: info.role,
                name: n.name.clone(),
                location: self.found.attributes.len() as u32,
            });
        }
    }

    /// A vertex shader `out`, at the next free location.
    fn varying(&mut self, d: &Declaration) {
        for n in &d.names {
            self.found.varyings.push(Varying {
                name: n.name.clone(),
                type_name: d.type_name.clone(),
                array: n.array,
                qualifiers: d.qualifiers.clone(),
                location: self.next_varying,
            });
            self.next_varying += locations_of(&d.type_name, n.array);
        }
    }

    /// The vertex shader writes `fcolor` as a vec3, and declares no material value both as
    /// an attribute and a uniform (they are one role each).
    fn check_vertex_outputs(&mut self, vsrc: &ShaderSource) {
        match self.found.varyings.iter().find(|v| v.name == COLOR_OUTPUT) {
            None => self.errors.push(format!(
                "{}: declares no `out vec3 {COLOR_OUTPUT}`: the course's vertex shader sends the \
                 vertex's colour to the fragment shader in `{COLOR_OUTPUT}`",
                vsrc.name
            )),
            Some(v) if v.type_name != "vec3" || v.array.is_some() => self.errors.push(format!(
                "{}: `out {} {COLOR_OUTPUT}` must be a vec3 (the vertex's colour)",
                vsrc.name, v.type_name
            )),
            Some(_) => {}
        }
        for a in &self.found.attributes {
            if self.found.uniforms.iter().any(|u| u.role == Some(a.role)) {
                self.errors.push(format!(
                    "{}: `{}` is declared both `in` and `uniform`",
                    vsrc.name, a.name
                ));
            }
        }
    }

    /// The fragment shader's declarations: its uniforms, `in`s matching the vertex shader's
    /// `out`s, and exactly one colour output.
    fn fragment(&mut self, fsrc: &ShaderSource, fscan: &Scan) {
        let mut outputs = 0;
        for d in &fscan.declarations {
            match d.storage {
                Storage::Uniform => self.uniform(fsrc, d),
                Storage::In => {
                    for n in &d.names {
                        let at = fsrc.at(n.span.start);
                        match self.found.varyings.iter().find(|v| v.name == n.name) {
                            Some(v) if v.type_name == d.type_name && v.array == n.array => {}
                            Some(v) => self.errors.push(format!(
                                "{at}: `in {} {}` does not match the vertex shader's `out {} {}`",
                                d.type_name, n.name, v.type_name, v.name
                            )),
                            None => self.errors.push(format!(
                                "{at}: `in {} {}`: the vertex shader has no `out` of that name",
                                d.type_name, n.name
                            )),
                        }
                    }
                }
                Storage::Out => {
                    for n in &d.names {
                        outputs += 1;
                        if outputs > 1 {
                            self.errors.push(format!(
                                "{}: `out {} {}`: the fragment shader writes one colour",
                                fsrc.at(n.span.start),
                                d.type_name,
                                n.name
                            ));
                        }
                    }
                }
            }
        }
        if outputs == 0 {
            self.errors.push(format!(
                "{}: declares no `out vec4` colour (FragColor)",
                fsrc.name
            ));
        }
    }

    /// How many lights the uniforms receive: the size of `posFocus` and `colorFocus`, which
    /// must agree.
    fn lights(&mut self, vsrc: &ShaderSource) -> u32 {
        let array_of = |role: Role| {
            self.found
                .uniforms
                .iter()
                .find(|u| u.role == Some(role))
                .map(|u| u.array.unwrap_or(1))
        };
        match (array_of(Role::LightPosition), array_of(Role::LightColor)) {
            (Some(a), Some(b)) if a != b => {
                self.errors.push(format!(
                    "{}: posFocus holds {a} lights and colorFocus {b}: give both the same size",
                    vsrc.name
                ));
                0
            }
            (Some(a), _) | (None, Some(a)) => a,
            (None, None) => 0,
        }
    }
}
