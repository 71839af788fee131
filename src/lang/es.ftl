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
# El visor (gouraud-view): el panel, la ayuda de las teclas y el resumen de la sonda.
view-save = guardar la escena (s)
view-split = dividir (v)
view-reset = vista inicial (r)
view-probe-detail = sonda: vértices y focos
view-drawn = dibujado
view-overlays = superposiciones
view-shading = sombreado
view-mode = sombreado
view-flat = plano
view-smooth = de Gouraud
view-fragment = por fragmento
view-background = fondo
view-split-note = (los paneles de la división mantienen su sombreado)
view-normals = normal
view-normals-face = por cara
view-normals-vertex = por vértice
view-normals-file = del fichero
view-crease = ángulo de arista °
view-terms = términos
view-ambient = luz ambiente
view-diffuse = reflexión difusa
view-specular = especular
view-lights = focos ({ $count })
view-light = foco { $i } ({ $kind })
view-kind-point = puntual
view-kind-directional = direccional
view-kind-spot = spot
view-colour = color
view-position = posición
view-space = espacio
view-world = mundo
view-camera = cámara
view-materials = materiales
view-object = objeto { $i } ({ $what })
view-mesh-materials = cambia los { $count } materiales de la malla (la sustitución del formato de escena)
view-stacks = paralelos
view-slices = meridianos
view-triangles = { $count } triángulos por fotograma
view-frame-ms = { $ms } ms por fotograma
view-frame-unmeasured = tiempo por fotograma: aún no medido
view-keys-title = gouraud-view: ratón y teclas
view-mouse-orbit = gira alrededor del punto de mira (gira el objeto)
view-mouse-pan = desplaza la vista
view-mouse-zoom = acerca / aleja (la distancia, o la altura de la vista en ortográfica)
view-mouse-click = sonda del píxel (sus números en el panel y en la salida de error)
view-key-mode = sombreado: de Gouraud -> plano -> por fragmento
view-key-normals = normal: por cara -> por vértice -> del fichero
view-key-ambient = luz ambiente sí/no
view-key-diffuse = reflexión difusa (Lambert) sí/no
view-key-specular = especular (Phong) sí/no
view-key-material = material: el de la escena -> mate -> plástico rojo -> metal amarillo -> metal gris
view-key-space = foco en el espacio de la cámara / del mundo (se queda donde está hasta que la cámara se mueve)
view-key-next-light = selecciona el foco siguiente
view-key-move-light = mueve el foco a la izquierda/derecha/arriba/abajo en la vista
view-key-light-depth = acerca / aleja el foco del observador
view-key-reset = vuelve a la cámara de la escena
view-key-screenshot = guarda una captura (gouraud-view-NNN.png, en la carpeta actual)
view-key-save = guarda la escena editada (gouraud-view-NNN.toml, en la carpeta actual)
view-key-panel = muestra / oculta el panel
view-key-wireframe = superposición: alambre (aristas de los triángulos) sí/no
view-key-overlay-normals = superposición: normales (por vértice; por cara desde los centros) sí/no
view-key-vertices = superposición: vértices (cada vértice con su color iluminado) sí/no
view-key-provoking = superposición: vértice provocador (plano: el vértice del que el triángulo toma el color) sí/no
view-key-lights = superposición: focos (la posición de cada foco, de su color) sí/no
view-key-split = vista dividida (--split, o flat,smooth,fragment) / una vista
view-key-help = muestra este mapa de teclas
view-key-quit = sale
# gouraud-view --shader: los paneles del estudiante.
view-student = tu shader
view-student-drawing = { $file }: dibujando
view-pane-lecture = lección ({ $mode })
view-pane-yours = el tuyo ({ $file })
view-pane-difference = |lección − el tuyo| × { $scale }
