# El texto de gouraud para un lector, en castellano: los términos de la lección (luz
# ambiente, reflexión difusa, especular, foco, sombreado plano / de Gouraud, normal por cara /
# por vértice).
mode-flat = sombreado plano
mode-smooth = sombreado de Gouraud
mode-fragment = sombreado por fragmento
mode-diff = diferencia (x16)
normals-face = normal por cara
normals-vertex = normal por vértice
normals-file = normales del fichero
face-front = cara frontal
face-back = cara trasera
probe-background = píxel { $x },{ $y }: fondo { $colour } (ninguna superficie cubre el centro del píxel)
probe-png = PNG ({ $shading }): rgb8 = { $rgb }
probe-hit = píxel { $x },{ $y }: objeto { $object }, triángulo { $triangle } ({ $face }), profundidad { $depth }, { $normals }
probe-material = material: ka { $ka } kd { $kd } ks { $ks } n { $n }
probe-emission = {" "}ke { $ke }
probe-constant = luz ambiente Ia*ka + ke = { $colour }
probe-vertex = vértice { $k } (vértice { $index } de la malla): P = { $p }, N = { $n }, V = { $v }
probe-vertex-last = vértice { $k }, el último (vértice { $index } de la malla): P = { $p }, N = { $n }, V = { $v }
probe-unlit = ninguna (sin iluminación)
probe-vertex-colour = color del vértice { $colour }: kd = { $kd }, ka = { $ka }, Ia*ka + ke = { $constant }
probe-light = foco { $light }: L = { $l }, R = { $r }, N.L = { $ndl } (Φ = { $phi }°), R.V = { $rdv } (α = { $alpha }°)
probe-strength = , intensidad { $strength }
probe-terms = reflexión difusa If*kd*max(N.L,0) = { $diffuse }, especular If*ks*max(R.V,0)^n = { $specular }
probe-colour = color = { $colour }
probe-barycentric = baricéntricas (corrección de perspectiva): { $weights }
probe-flat = plano      (color del vértice 2): { $colour }
probe-smooth = Gouraud    (colores ponderados): { $colour }
probe-fragment = fragmento  (modelo en P = { $p }, N = { $n }): { $colour }
probe-none = ninguna
probe-at-fragment = en el fragmento: V = { $v }
