#!/usr/bin/env python3
"""Writes the corpus's data fixtures, tests/job_corpus/data/ (committed; rerun only to change them).

Small, deterministic files, most of them with one defect each, for the jobs of the corpus to point
at. No third-party module: the MAT files are written by hand in the MAT v5 layout.
"""
import math
import os
import random
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")


def write(name, text, mode="w"):
    with open(os.path.join(HERE, name), mode, newline="" if mode == "w" else None) as f:
        f.write(text)


# --- a stick-slip rig record (identify's [greybox]): top speed, bit speed, torque on bit, WOB ---
def karnopp_friction(wb, applied, ts_, tc, g, band):
    """(3.57): stick inside the band while the applied torque is below the static level."""
    if abs(wb) < band:
        return applied if abs(applied) <= ts_ else math.copysign(ts_, applied)
    return (tc + (ts_ - tc) * math.exp(-g * abs(wb))) * math.copysign(1.0, wb)


def rig_rows(n=1000, ts=1e-3):
    """The torsional rig model with Karnopp's law (identification/torsional_rig_model.h), Euler at
    ts/20, sampled every ts: J = 3e-3, k = 1, c = 1e-3, Ts = 2.5, Tc = 1.0, decay 0.3, band 0.05."""
    J, k, c, ts_, tc, g, band = 3e-3, 1.0, 1e-3, 2.5, 1.0, 0.3, 0.05
    theta, wb = 2.0, 6.0
    h = ts / 20.0
    rows = []
    for i in range(n):
        t = i * ts
        top = 6.0 + 0.3 * math.sin(9.0 * t)
        applied = k * theta + c * (top - wb)
        rows.append((t, top, wb, karnopp_friction(wb, applied, ts_, tc, g, band), 500.0))
        for _ in range(20):
            applied = k * theta + c * (top - wb)
            dry = karnopp_friction(wb, applied, ts_, tc, g, band)
            theta += h * (top - wb)
            wb += h * (applied - dry) / J
    return rows


def tanks_csv():
    """Two tanks with Torricelli outflow (no overflow), Euler at 0.1 s, sampled every 4 s."""
    rows = []
    h1, h2 = 3.0, 3.0
    for k in range(200):
        u = 6.0 if (k // 25) % 2 else 3.0
        rows.append((4.0 * k, u, h2))
        for _ in range(40):
            d1 = 0.05 * u - 0.05 * math.sqrt(max(h1, 1e-3))
            d2 = 0.045 * math.sqrt(max(h1, 1e-3)) - 0.035 * math.sqrt(max(h2, 1e-3))
            h1 += 0.1 * d1
            h2 += 0.1 * d2
    return "time [s],u [V],y [V]\n" + "".join("%.1f,%.6f,%.6f\n" % r for r in rows)


RIG_HEADER = "time [s],top_speed [rad/s],bit_speed [rad/s],tob [N.m],wob [N]\n"


def rig_csv(rows):
    return RIG_HEADER + "".join("%.3f,%.6f,%.6f,%.6f,%.3f\n" % r for r in rows)


# --- drilling logs (fit-rop): depth, WOB, RPM, ROP --------------------------------------------
def rop_rows(n=200):
    rng = random.Random(13)
    rows = []
    for k in range(n):
        depth = 5000.0 + k
        wob = 10.0 + 20.0 * ((k * 7) % 23) / 22.0          # klb
        rpm = 60.0 + 60.0 * ((k * 5) % 17) / 16.0           # rpm
        rop = 25.0 * (wob / 20.0) ** 0.8 * (rpm / 90.0) ** 0.6 * math.exp(rng.gauss(0.0, 0.05))
        rows.append((depth, wob, rpm, rop))
    return rows


ROP_HEADER = "Depth (ft),WOB (klb),RPM (rpm),ROP (ft/h)\n"


def rop_csv(rows):
    return ROP_HEADER + "".join("%.1f,%.3f,%.3f,%.3f\n" % r for r in rows)


def identify_rows(n=300, ts=0.02):
    """A first-order plant y+ = 0.9 y + 0.1 u under a PRBS input: u (N.m) to y (m/s)."""
    rng = random.Random(7)
    u, y, rows = 1.0, 0.0, []
    for k in range(n):
        if k % 10 == 0:
            u = 1.0 if rng.random() > 0.5 else -1.0
        rows.append((k * ts, u, y + rng.gauss(0.0, 1e-3)))
        y = 0.9 * y + 0.1 * u
    return rows


ID_HEADER = "time [s],torque [N.m],speed [m/s]\n"


def id_csv(rows):
    return ID_HEADER + "".join("%.2f,%.6f,%.6f\n" % r for r in rows)


def identify_mimo_csv(n=300, ts=0.02):
    """A coupled two-input, two-output plant (a MIMO NARX's data): y1+ = 0.7 y1 + 0.1 y2 + 0.2 u1,
    y2+ = 0.5 y2 + 0.2 y1 + 0.3 u2, under PRBS inputs; u in N.m, y in m/s."""
    rng = random.Random(11)
    u1 = u2 = 1.0
    y1 = y2 = 0.0
    out = "time [s],u1 [N.m],u2 [N.m],y1 [m/s],y2 [m/s]\n"
    for k in range(n):
        if k % 8 == 0:
            u1 = 1.0 if rng.random() > 0.5 else -1.0
        if k % 13 == 0:
            u2 = 1.0 if rng.random() > 0.5 else -1.0
        out += "%.2f,%.6f,%.6f,%.6f,%.6f\n" % (k * ts, u1, u2, y1 + rng.gauss(0.0, 1e-3), y2 + rng.gauss(0.0, 1e-3))
        y1, y2 = 0.7 * y1 + 0.1 * y2 + 0.2 * u1, 0.5 * y2 + 0.2 * y1 + 0.3 * u2
    return out


def mat_v5(variables, declared_rows=None):
    """A MAT v5 file (little-endian) holding real double column vectors {name: [values]}; with
    declared_rows {name: rows}, that variable's header declares those rows whatever it holds."""
    header = b"MATLAB 5.0 MAT-file, written by tests/job_corpus/make_data.py".ljust(116, b" ")
    out = header + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    for name, values in variables.items():
        def element(kind, payload):
            pad = (-len(payload)) % 8
            return struct.pack("<II", kind, len(payload)) + payload + b"\0" * pad
        body = element(6, struct.pack("<II", 6, 0))                    # array flags: mxDOUBLE_CLASS
        rows = (declared_rows or {}).get(name, len(values))
        body += element(5, struct.pack("<ii", rows, 1))                 # dimensions N x 1
        body += element(1, name.encode())                               # name
        body += element(9, struct.pack("<%dd" % len(values), *values))  # real part
        out += struct.pack("<II", 14, len(body)) + body                 # miMATRIX
    return out


def las(rows, version="2.0", curve_lines=None):
    curves = curve_lines or ["DEPT.F      : measured depth", "WOB .KLB    : weight on bit",
                             "RPM .RPM    : rotary speed", "ROP .FT/HR  : rate of penetration"]
    text = "~Version information\n VERS. %s : CWLS LAS version\n WRAP. NO : one line per depth step\n" % version
    text += "~Well information\n WELL. CORPUS-1 : well\n NULL. -999.25 : null value\n"
    text += "~Curve information\n" + "".join(" %s\n" % c for c in curves)
    text += "~A  DEPT  WOB  RPM  ROP\n" + "".join("%.1f %.3f %.3f %.3f\n" % r for r in rows)
    return text


def witsml(rows, rop_unit="ft/h", extra_unit="Euc"):
    """A WITSML 1.4.1.1 depth log: DEPT (ft), WOB (klbf), RPM (rpm), ROP, and an unused curve GAS."""
    curves = [("DEPT", "ft"), ("WOB", "klbf"), ("RPM", "rpm"), ("ROP", rop_unit), ("GAS", extra_unit)]
    info = "".join(
        "<logCurveInfo uid=\"%s\"><mnemonic>%s</mnemonic><unit>%s</unit><typeLogData>double</typeLogData>"
        "</logCurveInfo>\n" % (m, m, u) for m, u in curves)
    data = "".join("<data>%.1f,%.3f,%.3f,%.3f,%.4f</data>\n" % (r + (0.5,)) for r in rows)
    return ("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<logs xmlns=\"http://www.witsml.org/schemas/1series\" version=\"1.4.1.1\">\n"
            "<log uidWell=\"w\" uidWellbore=\"wb\" uid=\"l\"><nameWell>CORPUS-1</nameWell><name>depth_log</name>\n"
            "<indexType>measured depth</indexType><direction>increasing</direction><indexCurve>DEPT</indexCurve>\n"
            "<nullValue>-999.25</nullValue>\n" + info +
            "<logData><mnemonicList>%s</mnemonicList><unitList>%s</unitList>\n" % (
                ",".join(m for m, _ in curves), ",".join(u for _, u in curves)) +
            data + "</logData></log></logs>\n")


def main():
    os.makedirs(HERE, exist_ok=True)
    rows = rop_rows()
    write("rop_log.csv", rop_csv(rows))
    write("rop_log_negative_depth.csv", rop_csv([(-d, w, n, r) for d, w, n, r in rows]))  # a negated depth column
    write("rop_constant_rop.csv", rop_csv([(d, w, n, 20.0) for d, w, n, _ in rows]))  # a placeholder ROP column
    write("rop_one_row.csv", rop_csv(rows[:1]))
    write("rop_header_only.csv", ROP_HEADER)
    write("empty.csv", "")
    bad = rop_csv(rows[:40]).splitlines(keepends=True)
    bad[6] = "5005.0,15.000,65.000\n"                                   # line 7: three cells of four
    write("rop_wrong_columns.csv", "".join(bad))
    bad = rop_csv(rows[:40]).splitlines(keepends=True)
    bad[9] = bad[9].replace(bad[9].split(",")[1], "twelve", 1)         # line 10: text in WOB
    write("rop_text_in_number.csv", "".join(bad))
    write("rop_nan.csv", ROP_HEADER + "".join("%.1f,%.3f,%.3f,NaN\n" % r[:3] for r in rows))  # ROP all NaN
    bad = rop_csv(rows[:40]).splitlines(keepends=True)
    bad[12] = "5011.0,inf,61.000,22.000\n"                              # line 13: an infinite WOB
    write("rop_inf.csv", "".join(bad))
    bad = rop_csv(rows[:40]).splitlines(keepends=True)
    bad[20] = "5019.0,1e308,61.000,22.000\n"                            # line 21: 1e308 klb overflows in N
    write("rop_overflow.csv", "".join(bad))
    write("rop_unknown_unit.csv", ROP_HEADER.replace("(klb)", "(klbz)") + rop_csv(rows)[len(ROP_HEADER):])
    write("rop_log.las", las(rows))
    write("rop_bad_header.las", las(rows, version="3.0"))               # VERS 3.0: not LAS 2.0
    write("rop_no_dot.las", las(rows, curve_lines=["DEPT F : measured depth", "WOB .KLB : weight on bit",
                                                   "RPM .RPM : rotary speed", "ROP .FT/HR : rate of penetration"]))
    write("rop_log.xml", witsml(rows, extra_unit="Pa"))                  # every unit known
    write("rop_unused_unknown_unit.xml", witsml(rows))                  # GAS in 'Euc', not used
    write("rop_used_unknown_unit.xml", witsml(rows, rop_unit="Euc"))    # ROP itself in 'Euc'
    full = witsml(rows[:30])
    write("rop_truncated.xml", full[: len(full) // 2])
    # Two runs of one wellbore logged under one name: the second log's depths follow the first's.
    first = witsml(rows[:40])
    second = witsml([(d + 100.0, w, n, r) for d, w, n, r in rows[:40]])
    log = lambda text: text[text.index("<log "):text.index("</log>") + len("</log>")] + "\n"
    write("rop_two_logs_one_name.xml", first[:first.index("<log ")] + log(first) + log(second) + "</logs>\n")

    ident = identify_rows()
    write("identify_log.csv", id_csv(ident))
    write("identify_mimo.csv", identify_mimo_csv())
    # Times in a unit 1e-300 of a second's: a step of 2e-302 s, which no logger has.
    corrupt = id_csv(ident).splitlines(keepends=True)
    corrupt[31] = "%.2f,%.6f,1e308\n" % (ident[30][0], ident[30][1])    # line 32: a corrupt output cell
    write("identify_corrupt_cell.csv", "".join(corrupt))
    lines = id_csv(ident).splitlines()
    write("identify_tiny_time_step.csv", lines[0] + "\n" + "".join(
        "%.3e,%s\n" % (float(time) * 1e-300, rest) for time, rest in (line.split(",", 1) for line in lines[1:])))
    write("identify_one_row.csv", id_csv(ident[:1]))
    bad = id_csv(ident).splitlines(keepends=True)
    bad[51] = "%.2f,NaN,%.6f\n" % (ident[50][0], ident[50][2])          # line 52: a null torque
    write("identify_nan.csv", "".join(bad))
    write("identify_irregular.csv", ID_HEADER + "".join(
        "%.3f,%.6f,%.6f\n" % (r[0] + (0.007 if k % 3 == 0 and k > 0 else 0.0), r[1], r[2]) for k, r in enumerate(ident)))
    mat = mat_v5({"t": [r[0] for r in ident], "u": [r[1] for r in ident], "y": [r[2] for r in ident]})
    write("identify_log.mat", mat, "wb")
    write("identify_truncated.mat", mat[: len(mat) // 3], "wb")
    # A header that declares more rows than its data hold (matio read the next variable's bytes).
    write("identify_rows_overstated.mat", mat_v5({"t": [r[0] for r in ident], "u": [r[1] for r in ident],
                                                  "y": [r[2] for r in ident]}, {"u": 2 * len(ident)}), "wb")
    # No time vector, but the logger's sample rate beside the signals (1x1, Hz), as fs.
    ts_log = ident[1][0] - ident[0][0]
    write("identify_rate.mat", mat_v5({"u": [r[1] for r in ident], "y": [r[2] for r in ident], "fs": [1.0 / ts_log]}), "wb")
    write("identify_not_a_mat.mat", "this is a text file, not a MAT file\n")

    rig = rig_rows()
    write("greybox_rig.csv", rig_csv(rig))
    write("greybox_tanks.csv", tanks_csv())
    write("greybox_rig_states.txt", "".join("%d\n" % (8 if 200 <= i < 700 else 0) for i in range(1000)))
    write("greybox_rig_states_short.txt", "".join("8\n" for _ in range(999)))

    # A signal for simulate's { type = "csv" } input, and one with text where a number belongs.
    sig = "time [s],rpm [rpm]\n" + "".join("%.3f,%.3f\n" % (0.01 * k, 6.0 * min(1.0, k / 3.0)) for k in range(6))
    write("signal_rpm.csv", sig)
    write("signal_text.csv", sig.replace("6.000\n", "six\n", 1))

    # Fit results for optimize's [intervals] from_fit, broken in three ways.
    write("rop_models_not_json.json", "{ \"derrick_rop_models\": [ {\"from_m\": 1524.0, \n")
    write("rop_models_wrong_type.json",
          "{\"derrick_rop_models\": [{\"from_m\": \"deep\", \"to_m\": 1554.0, \"depth_m\": 1539.0,"
          " \"coefficients\": [1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4],"
          " \"logged_median\": {\"wob_n\": 8e4, \"rotary_speed_rad_per_s\": 9.4, \"rop_m_per_s\": 0.002}}],"
          " \"normals\": {\"threshold_klb_in\": 0.5, \"normal_depth_ft\": 10000}, \"bit_diameter_m\": 0.2159}\n")
    write("rop_models_nine_coefficients.json",
          "{\"derrick_rop_models\": [{\"from_m\": 1524.0, \"to_m\": 1554.0, \"depth_m\": 1539.0,"
          " \"coefficients\": [1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4, 9.9],"
          " \"logged_median\": {\"wob_n\": 8e4, \"rotary_speed_rad_per_s\": 9.4, \"rop_m_per_s\": 0.002}}],"
          " \"normals\": {\"threshold_klb_in\": 0.5, \"normal_depth_ft\": 10000}, \"bit_diameter_m\": 0.2159}\n")
    write("rop_models.json",
          "{\"derrick_rop_models\": [{\"from_m\": 1524.0, \"to_m\": 1554.48, \"depth_m\": 1539.24,"
          " \"coefficients\": [1.57, 1.13e-05, 0.0, 0.0, 0.82, 0.58, 0.0, 0.0],"
          " \"logged_median\": {\"jet_force_n\": null, \"wob_n\": 88964.4, \"rotary_speed_rad_per_s\": 9.42,"
          " \"rop_m_per_s\": 0.00211}}],"
          " \"normals\": {\"threshold_klb_in\": 0.0, \"normal_depth_ft\": 10000.0}, \"bit_diameter_m\": 0.22225}\n")
    # The good file with one value a fit-rop run cannot give: a negative logged WOB, a normal depth of 0.
    good = open(os.path.join(HERE, "rop_models.json")).read()
    write("rop_models_logged_wob_negative.json", good.replace("\"wob_n\": 88964.4", "\"wob_n\": -1.0"))
    write("rop_models_normal_depth_zero.json", good.replace("\"normal_depth_ft\": 10000.0", "\"normal_depth_ft\": 0.0"))
    write("rop_models_threshold_above_max_wob.json", good.replace("\"threshold_klb_in\": 0.0", "\"threshold_klb_in\": 20.0"))
    write("rop_models_window_inside_out.json", good.replace("\"to_m\": 1554.48", "\"to_m\": 1500.0"))
    # ... a negative WOB exponent, a number past a double, no normals, a window without its medians.
    write("rop_models_wob_exponent_negative.json", good.replace("0.0, 0.82, 0.58", "0.0, -0.37, 0.58"))
    write("rop_models_overflow.json", good.replace("\"depth_m\": 1539.24", "\"depth_m\": 1e400"))
    write("rop_models_no_normals.json", good.replace(", \"normals\": {\"threshold_klb_in\": 0.0, \"normal_depth_ft\": 10000.0}", ""))
    write("rop_models_no_medians.json",
          good.replace(", \"logged_median\": {\"jet_force_n\": null, \"wob_n\": 88964.4, \"rotary_speed_rad_per_s\": 9.42,"
                       " \"rop_m_per_s\": 0.00211}", ""))
    # Identified models for simulate's [plant] type = "identified": a good OE(1,1,1), and one that is not JSON.
    write("models_oe11.json",
          "{\"derrick_models\": [{\"name\": \"oe11\", \"type\": \"oe\", \"sample_time_s\": 0.02,"
          " \"input\": {\"name\": \"torque\", \"unit\": \"N.m\"}, \"output\": {\"name\": \"speed\", \"unit\": \"m/s\"},"
          " \"discrete\": {\"nb\": 1, \"nf\": 1, \"nk\": 1, \"b\": [0.1], \"f\": [-0.9], \"offset\": 0.0}}]}\n")
    write("models_not_json.json", "derrick_models = oe22\n")
    # Damaged copies of the good one: text after the JSON value, a delay of 1.5 samples, an unstable pole.
    oe11 = ("{\"derrick_models\": [{\"name\": \"oe11\", \"type\": \"oe\", \"sample_time_s\": 0.02,"
            " \"input\": {\"name\": \"torque\", \"unit\": \"N.m\"}, \"output\": {\"name\": \"speed\", \"unit\": \"m/s\"},"
            " \"discrete\": {\"nb\": 1, \"nf\": 1, \"nk\": NK, \"b\": [0.1], \"f\": [F], \"offset\": 0.0}}]}")
    write("models_trailing_text.json", oe11.replace("NK", "1").replace("F", "-0.9") + " and more\n")
    write("models_nk_fraction.json", oe11.replace("NK", "1.5").replace("F", "-0.9") + "\n")
    write("models_unstable.json", oe11.replace("NK", "1").replace("F", "-1.5") + "\n")
    # An OE(1,1,1) with its continuous form (as identify writes it), for a controller closed around it:
    # 0.1 q^-1/(1 - 0.9 q^-1) at Ts = 0.02 s is, by ZOH, a/(s + a) with a = -ln(0.9)/Ts (the DC gain
    # 0.1/(1 - 0.9) = 1), written to 17 digits as identify writes it (simulate checks the copy).
    pole = -math.log(0.9) / 0.02
    oe11_continuous = ("{\"derrick_models\": [{\"name\": \"oe11\", \"type\": \"oe\", \"sample_time_s\": 0.02,"
          " \"input\": {\"name\": \"torque\", \"unit\": \"N.m\"}, \"output\": {\"name\": \"speed\", \"unit\": \"m/s\"},"
          " \"discrete\": {\"nb\": 1, \"nf\": 1, \"nk\": 1, \"b\": [0.1], \"f\": [-0.9], \"offset\": 0.0},"
          " \"continuous\": {\"method\": \"zoh\", \"numerator\": [POLE], \"denominator\": [1.0, POLE],"
          " \"dead_time_s\": 0.0, \"offset\": 0.0}}]}\n")
    write("models_oe11_continuous.json", oe11_continuous.replace("POLE", repr(pole)))
    # A key given twice in one entry (an edit whose old value stayed further down): refused.
    write("models_duplicate_key.json", oe11_continuous.replace("POLE", repr(pole)).replace(
        "\"sample_time_s\": 0.02,", "\"sample_time_s\": 0.02, \"sample_time_s\": 1.0,"))
    # The same with its continuous copy edited (a pole at 5.268 instead of the discrete model's).
    write("models_oe11_continuous_edited.json", oe11_continuous.replace("POLE", "5.268"))
    # A fitted grey-box model (the torsional rig, Karnopp law) for simulate's grey-box plant.
    write("models_greybox_rig.json",
          "{\"derrick_models\": [{\"name\": \"rig\", \"type\": \"greybox\", \"sample_time_s\": 0.001, \"substeps\": 2,"
          " \"source\": {\"model\": \"torsional_rig\", \"law\": \"karnopp\", \"scaling\": \"constant\","
          " \"stick\": \"switch\", \"elements\": 1},"
          " \"parameters\": [{\"name\": \"inertia\", \"value\": 0.003}, {\"name\": \"stiffness\", \"value\": 1.0},"
          " {\"name\": \"damping\", \"value\": 0.001}, {\"name\": \"stick_band\", \"value\": 0.05},"
          " {\"name\": \"static_excess\", \"value\": 1.5}, {\"name\": \"coulomb\", \"value\": 1.0},"
          " {\"name\": \"decay\", \"value\": 0.3}, {\"name\": \"viscous\", \"value\": 0.001}],"
          " \"initial_state\": [{\"name\": \"twist\", \"value\": 0.0}, {\"name\": \"bit_speed\", \"value\": 0.0}]}]}\n")

    # The same with its readable copies: "law" edited (simulate builds from source, so refuses it),
    # and an initial_state listed out of the model's order.
    greybox = open(os.path.join(HERE, "models_greybox_rig.json")).read()
    write("models_greybox_law_copy_edited.json", greybox.replace("\"substeps\": 2,", "\"substeps\": 2, \"law\": \"stribeck\","))
    # A hand-edited negative inertia (it simulated with exit 0).
    write("models_greybox_negative_inertia.json", greybox.replace("\"value\": 0.003}", "\"value\": -0.003}"))
    write("models_greybox_state_order.json",
          greybox.replace("[{\"name\": \"twist\", \"value\": 0.0}, {\"name\": \"bit_speed\"",
                          "[{\"name\": \"bit_speed\", \"value\": 0.0}, {\"name\": \"twist\""))

    # tuned.toml files as `derrick tune` would not write them, for simulate's [controller] from.
    write("tuned_other_type.toml", "[controller.drawworks]\ntype = \"adrc\"\npreset = \"prototype\"\npo = -3730.0\n")
    write("tuned_no_loop.toml", "[controller]\n")

    # Two models of one name (the first was used unseen), and an nk beyond an int (it wrapped).
    oe = oe11.replace("NK", "1").replace("F", "-0.9")
    write("models_name_twice.json", oe.replace("]}", ", " + oe[oe.index("[") + 1:oe.rindex("]")] + "]}", 1) + "\n")
    write("models_nk_huge.json", oe11.replace("NK", "1000000000000").replace("F", "-0.9") + "\n")


if __name__ == "__main__":
    main()
