# gouraud's text for a reader, English. The lecture's terms: ambient light, diffuse
# reflection, specular, light, flat / Gouraud shading, face / vertex normals.
mode-flat = flat shading
mode-smooth = Gouraud shading
mode-fragment = per-fragment shading
mode-diff = difference (x16)
normals-face = face normals
normals-vertex = vertex normals
normals-file = the file's normals
face-front = front face
face-back = back face
probe-background = pixel { $x },{ $y }: background { $colour } (no surface covers the pixel centre)
probe-png = PNG ({ $mode } mode): rgb8 = { $rgb }
probe-hit = pixel { $x },{ $y }: object { $object }, triangle { $triangle } ({ $face }), depth { $depth }, { $normals }
probe-material = material: ka { $ka } kd { $kd } ks { $ks } n { $n }
probe-emission = {" "}ke { $ke }
probe-constant = Ia*ka + ke = { $colour }
probe-vertex = vertex { $k } (mesh vertex { $index }): P = { $p }, N = { $n }, V = { $v }
probe-vertex-last = vertex { $k }, the last (mesh vertex { $index }): P = { $p }, N = { $n }, V = { $v }
probe-unlit = none (unlit)
probe-vertex-colour = vertex colour { $colour }: kd = { $kd }, ka = { $ka }, Ia*ka + ke = { $constant }
probe-light = light { $light }: L = { $l }, R = { $r }, N.L = { $ndl } (Φ = { $phi }°), R.V = { $rdv } (α = { $alpha }°)
probe-strength = , strength { $strength }
probe-terms = diffuse If*kd*max(N.L,0) = { $diffuse }, specular If*ks*max(R.V,0)^n = { $specular }
probe-colour = colour = { $colour }
probe-barycentric = barycentric (perspective-correct): { $weights }
probe-flat = flat     (vertex 2's colour): { $colour }
probe-smooth = smooth   (weighted colours): { $colour }
probe-fragment = fragment (model at P = { $p }, N = { $n }): { $colour }
probe-none = none
probe-at-fragment = at the fragment: V = { $v }
# The viewer (gouraud-view): its panel, key help and probe summary.
view-save = save scene (s)
view-split = split (v)
view-reset = reset view (r)
view-probe-detail = probe: vertices and lights
view-drawn = drawn
view-overlays = overlays
view-shading = shading
view-mode = mode
view-flat = flat
view-smooth = smooth
view-fragment = fragment
view-background = background
view-split-note = (the split's panes keep their own modes)
view-normals = normals
view-normals-face = face
view-normals-vertex = vertex
view-normals-file = file
view-crease = crease angle °
view-terms = terms
view-ambient = ambient
view-diffuse = diffuse
view-specular = specular
view-lights = lights ({ $count })
view-light = light { $i } ({ $kind })
view-kind-point = point
view-kind-directional = directional
view-kind-spot = spot
view-colour = colour
view-position = position
view-space = space
view-world = world
view-camera = camera
view-materials = materials
view-object = object { $i } ({ $what })
view-mesh-materials = sets all { $count } of the mesh's materials (the scene format's override)
view-stacks = stacks
view-slices = slices
view-triangles = { $count } triangles per frame
view-frame-ms = { $ms } ms per frame
view-frame-unmeasured = frame time: not measured yet
view-keys-title = gouraud-view: mouse and keys
view-mouse-orbit = orbit about the target (turn the object)
view-mouse-pan = pan
view-mouse-zoom = zoom (distance, or view height in orthographic)
view-mouse-click = probe the pixel (its numbers in the panel and on standard error)
view-key-mode = shading: smooth (Gouraud) -> flat -> per-fragment
view-key-normals = normals: face -> vertex -> file
view-key-ambient = ambient term on/off
view-key-diffuse = diffuse (Lambert) term on/off
view-key-specular = specular (Phong) term on/off
view-key-material = material: scene's -> matte -> red plastic -> yellow metal -> grey metal
view-key-space = light in camera / world space (stays where it is until the camera moves)
view-key-next-light = select the next light
view-key-move-light = move the light left/right/up/down in the view
view-key-light-depth = move the light towards / away from the viewer
view-key-reset = reset the view to the scene's camera
view-key-screenshot = save a screenshot (gouraud-view-NNN.png, current folder)
view-key-save = save the edited scene (gouraud-view-NNN.toml, current folder)
view-key-panel = show / hide the panel
view-key-wireframe = overlay: wireframe (triangle edges) on/off
view-key-overlay-normals = overlay: normals (vertex normals; face normals from the centres) on/off
view-key-vertices = overlay: vertices (each vertex in its lit colour) on/off
view-key-provoking = overlay: provoking (flat: the vertex whose colour a triangle takes) on/off
view-key-lights = overlay: lights (each light's position, in its colour) on/off
view-key-split = split view (--split, or flat,smooth,fragment) / one view
view-key-help = print this key map
view-key-quit = quit
# gouraud-view --shader: the student's panes.
view-student = student's shader
view-student-drawing = { $file }: drawing
view-pane-lecture = lecture ({ $mode })
view-pane-yours = yours ({ $file })
view-pane-difference = |lecture − yours| × { $scale }
