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
# El visor (gouraud-view): el tauler, l'ajuda de les tecles i el resum de la sonda.
view-save = desa l'escena (s)
view-split = divideix (v)
view-reset = vista inicial (r)
view-probe-detail = sonda: vèrtexs i focus
view-drawn = dibuixat
view-overlays = superposicions
view-shading = sombreig
view-mode = sombreig
view-flat = pla
view-smooth = de Gouraud
view-fragment = per fragment
view-background = fons
view-split-note = (els panells de la divisió mantenen el seu sombreig)
view-normals = normal
view-normals-face = per cara
view-normals-vertex = per vèrtex
view-normals-file = del fitxer
view-crease = angle d'aresta °
view-terms = termes
view-ambient = llum ambient
view-diffuse = reflexió difosa
view-specular = especular
view-lights = focus ({ $count })
view-light = focus { $i } ({ $kind })
view-kind-point = puntual
view-kind-directional = direccional
view-kind-spot = spot
view-colour = color
view-position = posició
view-space = espai
view-world = món
view-camera = càmera
view-materials = materials
view-object = objecte { $i } ({ $what })
view-mesh-materials = canvia tots { $count } els materials de la malla (la substitució del format d'escena)
view-stacks = paral·lels
view-slices = meridians
view-triangles = { $count } triangles per fotograma
view-frame-ms = { $ms } ms per fotograma
view-frame-unmeasured = temps per fotograma: encara no mesurat
view-keys-title = gouraud-view: ratolí i tecles
view-mouse-orbit = gira al voltant del punt de mira (gira l'objecte)
view-mouse-pan = desplaça la vista
view-mouse-zoom = apropa / allunya (la distància, o l'alçada de la vista en ortogràfica)
view-mouse-click = sonda del píxel (els seus nombres al tauler i a la sortida d'error)
view-key-mode = sombreig: de Gouraud -> pla -> per fragment
view-key-normals = normal: per cara -> per vèrtex -> del fitxer
view-key-ambient = llum ambient sí/no
view-key-diffuse = reflexió difosa (Lambert) sí/no
view-key-specular = especular (Phong) sí/no
view-key-material = material: el de l'escena -> mat -> plàstic vermell -> metall groc -> metall gris
view-key-space = focus a l'espai de la càmera / del món (es queda on és fins que la càmera es mou)
view-key-next-light = selecciona el focus següent
view-key-move-light = mou el focus a l'esquerra/dreta/amunt/avall a la vista
view-key-light-depth = apropa / allunya el focus de l'observador
view-key-reset = torna a la càmera de l'escena
view-key-screenshot = desa una captura (gouraud-view-NNN.png, a la carpeta actual)
view-key-save = desa l'escena editada (gouraud-view-NNN.toml, a la carpeta actual)
view-key-panel = mostra / amaga el tauler
view-key-wireframe = superposició: filferro (arestes dels triangles) sí/no
view-key-overlay-normals = superposició: normals (per vèrtex; per cara des dels centres) sí/no
view-key-vertices = superposició: vèrtexs (cada vèrtex amb el seu color il·luminat) sí/no
view-key-provoking = superposició: vèrtex provocador (pla: el vèrtex del qual el triangle pren el color) sí/no
view-key-lights = superposició: focus (la posició de cada focus, del seu color) sí/no
view-key-split = vista dividida (--split, o flat,smooth,fragment) / una vista
view-key-help = mostra aquest mapa de tecles
view-key-quit = surt
# gouraud-view --shader: les subfinestres de l'estudiant.
view-student = el teu shader
view-student-drawing = { $file }: dibuixant
view-pane-lecture = lliçó ({ $mode })
view-pane-yours = el teu ({ $file })
view-pane-difference = |lliçó − el teu| × { $scale }
