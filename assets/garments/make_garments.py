#!/usr/bin/env python3
"""Writes the shipped garment patterns (figurine-garment JSON, see README.md) and prints the
finished measurements per size. Our own drafts: simplified block patterns in cm, drafted for the
default size chart's women's EU sizes (assets/size_charts/default.json: chest +4 cm, waist +4 cm,
hip +2.5 cm per size step around size 38 = chest 88, waist 79, hip 99 cm).

Run: python3 assets/garments/make_garments.py  (rewrites assets/garments/*.json)."""
import json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
SIZES = ["34", "36", "38", "40", "42", "44", "46"]
JERSEY = {"name": "cotton jersey", "areal_density_g_m2": 160, "stretch_compliance": 2e-5,
          "shear_compliance": 1e-4, "bend_compliance": 0.05, "thickness_mm": 1.0, "friction": 0.5}
WOVEN = {"name": "cotton twill", "areal_density_g_m2": 220, "stretch_compliance": 5e-6,
         "shear_compliance": 1e-5, "bend_compliance": 0.02, "thickness_mm": 1.0, "friction": 0.45}
VISCOSE = {"name": "viscose crepe", "areal_density_g_m2": 140, "stretch_compliance": 1e-5,
           "shear_compliance": 1e-4, "bend_compliance": 0.08, "thickness_mm": 0.6, "friction": 0.4}


def panel(name, pts, grade, region, side, anchor):
    return {"name": name, "points": pts, "grade_cm_per_step": grade, "grain": [0, 1],
            "placement": {"region": region, "side": side, "anchor_y_cm": anchor}}


def mirror(pts, grade):
    """Mirror x -> -x and keep the outline counter-clockwise (reverse the order)."""
    n = len(pts)
    order = [0] + list(range(n - 1, 0, -1))
    return [[-pts[i][0], pts[i][1]] for i in order], [[-grade[i][0], grade[i][1]] for i in order]


def side(panel_name, f, t, rev=False):
    s = {"panel": panel_name, "from": f, "to": t}
    if rev:
        s["reversed"] = True
    return s


def tshirt():
    # Front/back: 0 hem L, 1 hem R, 2 armpit R, 3 shoulder tip R, 4 neck R, 5 centre neck,
    # 6 neck L, 7 shoulder tip L, 8 armpit L ("R" = +x; seen from outside).
    def body(neck_drop):
        pts = [[-27.5, 0], [27.5, 0], [23.7, 42], [19, 60], [10, 62], [0, 62 - neck_drop], [-10, 62],
               [-19, 60], [-23.7, 42]]
        g = [[-1, 0], [1, 0], [1, 0], [0.5, 0.7], [0.25, 0.7], [0, 0.7], [-0.25, 0.7],
             [-0.5, 0.7], [-1, 0]]
        return pts, g
    fp, fg = body(7)
    bp, bg = body(2)
    # Sleeve: 0 hem L, 1 hem R, 2 underarm R, 3 cap top, 4 underarm L.
    sp = [[-17, 0], [17, 0], [17.5, 12], [0, 17.8], [-17.5, 12]]
    sg = [[-0.5, 0], [0.5, 0], [0.75, 0], [0, 0.35], [-0.75, 0]]
    panels = [panel("front", fp, fg, "torso", "front", 60), panel("back", bp, bg, "torso", "back", 60),
              panel("left_sleeve", sp, sg, "left_arm", "left", 17.8),
              panel("right_sleeve", sp, sg, "right_arm", "right", 17.8)]
    seams = [
        {"name": "left_side", "a": side("front", 1, 2), "b": side("back", 0, 8, True)},
        {"name": "right_side", "a": side("front", 0, 8, True), "b": side("back", 1, 2)},
        {"name": "left_shoulder", "a": side("front", 3, 4), "b": side("back", 7, 6, True)},
        {"name": "right_shoulder", "a": side("front", 7, 6, True), "b": side("back", 3, 4)},
        {"name": "left_armhole_front", "a": side("left_sleeve", 4, 3, True), "b": side("front", 2, 3)},
        {"name": "left_armhole_back", "a": side("left_sleeve", 2, 3), "b": side("back", 8, 7, True)},
        {"name": "right_armhole_front", "a": side("right_sleeve", 2, 3), "b": side("front", 8, 7, True)},
        {"name": "right_armhole_back", "a": side("right_sleeve", 4, 3, True), "b": side("back", 2, 3)},
        {"name": "left_underarm", "a": side("left_sleeve", 1, 2), "b": side("left_sleeve", 0, 4, True)},
        {"name": "right_underarm", "a": side("right_sleeve", 1, 2), "b": side("right_sleeve", 0, 4, True)},
    ]
    measures = [{"name": "chest", "region": "chest", "y_cm": 38,
                 "panels": ["front", "back"]},
                {"name": "waist", "region": "waist", "y_cm": 20, "grade_y_cm_per_step": 0.2,
                 "panels": ["front", "back"]},
                {"name": "hip", "region": "hip", "y_cm": 2, "panels": ["front", "back"]},
                {"name": "upper_arm", "region": "upper_arm", "y_cm": 8, "panels": ["left_sleeve"]}]
    return {"name": "tshirt", "description": "Short-sleeved T-shirt, set-in sleeves, body flared slightly to the hem, "
            "crew neck; about 8 cm chest and 10 cm hip ease.", "fabric": JERSEY, "panels": panels, "seams": seams,
            "measures": measures}


def skirt():
    # 0 hem L, 1 hem R, 2 hip R, 3 waist R, 4 waist L, 5 hip L. The full hip width is reached
    # 15 cm below the waist line, where the figurines' hip plane lies.
    pts = [[-32, 0], [32, 0], [26.25, 45], [20.25, 60], [-20.25, 60], [-26.25, 45]]
    g = [[-0.8, 0], [0.8, 0], [0.625, 0], [1, 0], [-1, 0], [-0.625, 0]]
    panels = [panel("front", pts, g, "pelvis", "front", 60), panel("back", pts, g, "pelvis", "back", 60)]
    seams = [{"name": "left_side", "a": side("front", 1, 3), "b": side("back", 0, 4, True)},
             {"name": "right_side", "a": side("front", 0, 4, True), "b": side("back", 1, 3)}]
    measures = [{"name": "waist", "region": "waist", "y_cm": 59.5, "panels": ["front", "back"]},
                {"name": "hip", "region": "hip", "y_cm": 45, "panels": ["front", "back"]}]
    return {"name": "skirt", "description": "A-line skirt to the knee, front and back panels, side "
            "seams; 2 cm waist ease, 6 cm hip ease.", "fabric": WOVEN, "panels": panels,
            "seams": seams, "measures": measures}


def shorts():
    # Front left leg seen from the front (+x = body's left = outseam):
    # 0 inseam hem, 1 outseam hem, 2 outseam hip, 3 waist out, 4 waist centre front,
    # 5 centre front at the hip, 6 crotch point.
    fp = [[-15, 0], [15, 0], [16.5, 30], [14.5, 46], [-7, 46], [-9, 32], [-17.5, 18]]
    fg = [[-0.4, 0], [0.4, 0], [0.35, 0], [0.5, 0.3], [-0.5, 0.3], [-0.3, 0], [-0.4, 0]]
    # Back left leg seen from behind (-x = body's left = outseam), built as a right-hand draft and
    # mirrored: 0 inseam hem, 1 outseam hem, 2 outseam hip, 3 waist out, 4 waist centre back,
    # 5 centre back at the hip, 6 crotch point.
    bp_r = [[-17, 0], [17, 0], [18, 30], [15.5, 46], [-5.5, 48], [-10, 32], [-22.5, 18]]
    bg_r = [[-0.4, 0], [0.4, 0], [0.275, 0], [0.5, 0.3], [-0.5, 0.3], [-0.3, 0], [-0.4, 0]]
    bp, bg = mirror(bp_r, bg_r)  # back left: outseam at -x
    fpr, fgr = mirror(fp, fg)    # front right: outseam at -x
    panels = [panel("left_front", fp, fg, "left_leg", "front", 18),
              panel("right_front", fpr, fgr, "right_leg", "front", 18),
              panel("left_back", bp, bg, "left_leg", "back", 18),
              panel("right_back", bp_r, bg_r, "right_leg", "back", 18)]
    # Mirrored indices: original k -> (n - k) % n with n = 7.
    m = lambda k: (7 - k) % 7
    seams = [
        {"name": "left_outseam", "a": side("left_front", 1, 3), "b": side("left_back", m(1), m(3), True)},
        {"name": "right_outseam", "a": side("right_front", m(1), m(3), True), "b": side("right_back", 1, 3)},
        {"name": "left_inseam", "a": side("left_front", 0, 6, True), "b": side("left_back", m(0), m(6))},
        {"name": "right_inseam", "a": side("right_front", m(0), m(6)), "b": side("right_back", 0, 6, True)},
        {"name": "centre_front", "a": side("left_front", 6, 4, True), "b": side("right_front", m(6), m(4))},
        {"name": "centre_back", "a": side("right_back", 6, 4, True), "b": side("left_back", m(6), m(4))},
    ]
    measures = [{"name": "waist", "region": "waist", "y_cm": 45, "grade_y_cm_per_step": 0.3,
                 "panels": ["left_front", "right_front", "left_back", "right_back"]},
                {"name": "hip", "region": "hip", "y_cm": 32,
                 "panels": ["left_front", "right_front", "left_back", "right_back"]},
                {"name": "thigh", "region": "thigh", "y_cm": 17, "panels": ["left_front", "left_back"]}]
    return {"name": "shorts", "description": "Walking shorts, four panels (front and back per leg), "
            "side, inside leg, centre front and centre back seams.", "fabric": WOVEN,
            "panels": panels, "seams": seams, "measures": measures}


def dress():
    # Sleeveless shift dress to the knee, front/back: 0 hem L, 1 hem R, 2 hip R, 3 waist R,
    # 4 armpit R, 5 shoulder R, 6 neck R, 7 centre neck, 8 neck L, 9 shoulder L, 10 armpit L,
    # 11 waist L, 12 hip L.
    def body(neck_drop):
        pts = [[-29, 0], [29, 0], [26.5, 42], [22.5, 62], [24, 78], [17, 98], [10, 100],
               [0, 100 - neck_drop], [-10, 100], [-17, 98], [-24, 78], [-22.5, 62], [-26.5, 42]]
        g = [[-0.7, 0], [0.7, 0], [0.625, 0], [1, 0.3], [1, 0.5], [0.5, 0.7], [0.25, 0.7],
             [0, 0.7], [-0.25, 0.7], [-0.5, 0.7], [-1, 0.5], [-1, 0.3], [-0.625, 0]]
        return pts, g
    fp, fg = body(8)
    bp, bg = body(3)
    panels = [panel("front", fp, fg, "torso", "front", 98), panel("back", bp, bg, "torso", "back", 98)]
    seams = [
        {"name": "left_side", "a": side("front", 1, 4), "b": side("back", 0, 10, True)},
        {"name": "right_side", "a": side("front", 0, 10, True), "b": side("back", 1, 4)},
        {"name": "left_shoulder", "a": side("front", 5, 6), "b": side("back", 9, 8, True)},
        {"name": "right_shoulder", "a": side("front", 9, 8, True), "b": side("back", 5, 6)},
    ]
    measures = [{"name": "chest", "region": "chest", "y_cm": 76, "grade_y_cm_per_step": 0.45,
                 "panels": ["front", "back"]},
                {"name": "waist", "region": "waist", "y_cm": 62, "grade_y_cm_per_step": 0.3,
                 "panels": ["front", "back"]},
                {"name": "hip", "region": "hip", "y_cm": 42, "panels": ["front", "back"]}]
    return {"name": "dress", "description": "Sleeveless shift dress to the knee, front and back, "
            "side and shoulder seams; about 8 cm chest, 11 cm waist, 7 cm hip ease.",
            "fabric": VISCOSE, "panels": panels, "seams": seams, "measures": measures}


def width_at(pts, y):
    xs = []
    for i in range(len(pts)):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        if (a[1] <= y < b[1]) or (b[1] <= y < a[1]):
            xs.append(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
    xs.sort()
    return sum(xs[i + 1] - xs[i] for i in range(0, len(xs) - 1, 2))


def main():
    chart = json.load(open(os.path.join(HERE, "..", "size_charts", "default.json")))
    body = {s["label"]: s for s in chart["sizes"] if s["sex"] == "female" and s["system"] == "EU"}
    for g in (tshirt(), skirt(), shorts(), dress()):
        rows = {label: [] for label in SIZES}
        for m in g["measures"]:
            ease = []
            for label in SIZES:
                step = SIZES.index(label) - SIZES.index("38")
                total = 0.0
                for pn in m["panels"]:
                    p = next(p for p in g["panels"] if p["name"] == pn)
                    pts = [[x + gx * step, y + gy * step]
                           for (x, y), (gx, gy) in zip(p["points"], p["grade_cm_per_step"])]
                    total += width_at(pts, m["y_cm"] + m.get("grade_y_cm_per_step", 0) * step)
                b = body[label].get(m["region"] + "_girth")
                rows[label].append(f"{m['name']} {total:.1f}" + (f" ({b})" if b else ""))
                if b:
                    ease.append(round(total - b, 1))
            # The intended ease per size: what the fit verdict compares the draped ease with.
            if len(ease) == len(SIZES):
                m["design_ease_cm"] = ease
        doc = {"format": "figurine-garment", "version": 1, "name": g["name"],
               "description": g["description"], "units": "cm", "sex": "female",
               "size_chart": "assets/size_charts/default.json", "sizes": SIZES, "base_size": "38",
               "seam_tolerance": {"cm": 1.0, "fraction": 0.03}, "fabric": g["fabric"],
               # Layer from the skin outwards: the T-shirt is worn over a skirt's or shorts'
               # waistband (untucked), so it is draped after and over them.
               "layer": 2 if g["name"] == "tshirt" else 1,
               "panels": g["panels"], "seams": g["seams"], "measures": g["measures"]}
        with open(os.path.join(HERE, g["name"] + ".json"), "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(f"{g['name']}: finished girth (body girth) cm")
        for label in SIZES:
            print(f"  {label}: " + ", ".join(rows[label]))

if __name__ == "__main__":
    main()
