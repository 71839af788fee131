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
