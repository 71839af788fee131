# El text de gouraud per a un lector, en català: els termes de la lliçó (llum ambient,
# reflexió difosa, especular, focus, sombreig pla / de Gouraud, normal per cara / per vèrtex).
mode-flat = sombreig pla
mode-smooth = sombreig de Gouraud
mode-fragment = sombreig per fragment
mode-diff = diferència (x16)
normals-face = normal per cara
normals-vertex = normal per vèrtex
normals-file = normals del fitxer
face-front = cara frontal
face-back = cara posterior
probe-background = píxel { $x },{ $y }: fons { $colour } (cap superfície cobreix el centre del píxel)
probe-png = PNG ({ $shading }): rgb8 = { $rgb }
probe-hit = píxel { $x },{ $y }: objecte { $object }, triangle { $triangle } ({ $face }), profunditat { $depth }, { $normals }
probe-material = material: ka { $ka } kd { $kd } ks { $ks } n { $n }
probe-emission = {" "}ke { $ke }
probe-constant = llum ambient Ia*ka + ke = { $colour }
probe-vertex = vèrtex { $k } (vèrtex { $index } de la malla): P = { $p }, N = { $n }, V = { $v }
probe-vertex-last = vèrtex { $k }, l'últim (vèrtex { $index } de la malla): P = { $p }, N = { $n }, V = { $v }
probe-unlit = cap (sense il·luminació)
probe-vertex-colour = color del vèrtex { $colour }: kd = { $kd }, ka = { $ka }, Ia*ka + ke = { $constant }
probe-light = focus { $light }: L = { $l }, R = { $r }, N.L = { $ndl } (Φ = { $phi }°), R.V = { $rdv } (α = { $alpha }°)
probe-strength = , intensitat { $strength }
probe-terms = reflexió difosa If*kd*max(N.L,0) = { $diffuse }, especular If*ks*max(R.V,0)^n = { $specular }
probe-colour = color = { $colour }
probe-barycentric = baricèntriques (correcció de perspectiva): { $weights }
probe-flat = pla        (color del vèrtex 2): { $colour }
probe-smooth = Gouraud    (colors ponderats): { $colour }
probe-fragment = fragment   (model a P = { $p }, N = { $n }): { $colour }
probe-none = cap
probe-at-fragment = al fragment: V = { $v }
