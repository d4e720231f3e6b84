// The page's browser test, run by tests/it/web.rs (cargo test): headless Debian Chromium
// driven by playwright-core (never a downloaded browser). Prints one JSON line of results and
// exits non-zero on the first failed check.
//
// Environment: IKCHAIN_URL (the served web/dist), IKCHAIN_INPUTS (the fixed input sequence,
// JSON), IKCHAIN_REFERENCE (the native app's scene layer for it, raw RGBA), IKCHAIN_OUT (a
// folder for downloads and the screenshot), IKCHAIN_MAX_DIFF (allowed channel difference).
import { chromium } from "playwright-core";
import fs from "node:fs";
import path from "node:path";
import zlib from "node:zlib";
import { screens } from "./screens.mjs";

const url = process.env.IKCHAIN_URL;
// Each step's time on stderr (the test shows it), to see where a slow run spends it.
const began = Date.now();
const stamp = (what) => console.error(`${((Date.now() - began) / 1000).toFixed(1)} s: ${what}`);
const out = process.env.IKCHAIN_OUT;
const results = {};
const fail = (what) => {
  console.log(JSON.stringify({ ...results, failed: what }));
  process.exit(1);
};
const check = (ok, what) => {
  if (!ok) fail(what);
};

const browser = await chromium.launch({
  executablePath: process.env.IKCHAIN_CHROMIUM || "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 860 }, acceptDownloads: true });
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });

  // Each step that needs a fresh page opens its own URL (a new document, never the old one).
  let visits = 0;
  const open = async (query, hash = "") => {
    visits++;
    const sep = url.includes("?") ? "&" : "?";
    await page.goto(url + sep + (query ? query + "&" : "") + "visit=" + visits + hash);
    await page.waitForFunction((n) => window.ikchain !== undefined && window.ikchain.exports !== undefined
      && new URLSearchParams(location.search).get("visit") === String(n), visits, { timeout: 20000 });
  };

  // 1. The page runs: the pointer moves the effector. Its first frame comes within a second
  // of the load.
  await open("");
  await page.waitForFunction(() => window.ikchain.timing.firstFrame !== undefined, null, { timeout: 5000 });
  results.first_frame_ms = await page.evaluate(() => window.ikchain.timing.firstFrame);
  check(results.first_frame_ms <= 1000, `the first frame ${results.first_frame_ms} ms after the load`);
  const box = await page.locator("#ikchain").boundingBox();
  const [cw, ch] = await page.evaluate(() => window.ikchain.size);
  // The canvas fills the stage; the app's picture is the centred, uniformly scaled area in it.
  const fitIn = (b, w, h) => {
    const scale = Math.min(b.width / w, b.height / h);
    return { x: b.x + (b.width - w * scale) / 2, y: b.y + (b.height - h * scale) / 2, scale };
  };
  const area = fitIn(box, cw, ch);
  const client = (x, y) => [area.x + x * area.scale, area.y + y * area.scale];
  // At this size the stage is smaller than the app's canvas: frames are drawn at the app's
  // size, so canvas pixels are app pixels (what effectorAt reads).
  const backing = await page.evaluate(() => [document.getElementById("ikchain").width, document.getElementById("ikchain").height]);
  check(backing.join() === `${cw},${ch}`, `at devicePixelRatio 1 on a small stage the canvas is ${backing}, not the app's ${cw}x${ch}`);
  // The effector is a green disc (#b8f05a): the centre of its pixels near where it should be,
  // found in the page (only the numbers come back).
  const effectorAt = (x, y) => page.evaluate(([x, y]) => {
    const c = document.getElementById("ikchain");
    const x0 = Math.max(0, x - 30), y0 = Math.max(0, y - 30);
    const w = Math.min(c.width, x + 30) - x0, h = Math.min(c.height, y + 30) - y0;
    const d = c.getContext("2d").getImageData(x0, y0, w, h).data;
    let [sx, sy, n] = [0, 0, 0];
    for (let j = 0; j < h; j++) {
      for (let i = 0; i < w; i++) {
        const o = (j * w + i) * 4;
        if (Math.abs(d[o] - 0xb8) < 12 && Math.abs(d[o + 1] - 0xf0) < 12 && Math.abs(d[o + 2] - 0x5a) < 12) {
          sx += x0 + i; sy += y0 + j; n++;
        }
      }
    }
    return n > 0 ? [sx / n, sy / n, n] : null;
  }, [x, y]);
  // Bytes out of the page as base64 (a JSON array of millions of numbers takes seconds).
  const base64 = "(u8) => { let s = ''; for (let k = 0; k < u8.length; k += 0x8000) " +
    "s += String.fromCharCode.apply(null, u8.subarray(k, k + 0x8000)); return btoa(s); }";
  results.effector = [];
  for (const [x, y] of [[900, 260], [420, 200], [500, 560], [820, 470]]) {
    const [px, py] = client(x, y);
    await page.mouse.move(px, py, { steps: 8 });
    await page.waitForTimeout(250);
    const e = await effectorAt(x, y);
    check(e !== null, `no effector near ${x},${y}`);
    const d = Math.hypot(e[0] - x, e[1] - y);
    results.effector.push(Math.round(d * 100) / 100);
    check(d <= 3, `effector ${d.toFixed(2)} px from the pointer at ${x},${y}`);
  }

  stamp("1b.");
  // 1b. Scaled by CSS to a smaller browser window (letterboxed: the canvas keeps its shape),
  // the pointer still lands where it points in canvas pixels.
  await page.setViewportSize({ width: 900, height: 420 });
  await page.waitForTimeout(200);
  const content = await page.evaluate(() => {
    const r = document.getElementById("ikchain").getBoundingClientRect();
    const [w, h] = window.ikchain.size;
    const scale = Math.min(r.width / w, r.height / h);
    return { x: r.left + (r.width - w * scale) / 2, y: r.top + (r.height - h * scale) / 2, scale };
  });
  results.scaled = { scale: Math.round(content.scale * 1000) / 1000, effector: [] };
  check(content.scale < 0.9, `the canvas was not scaled down (${content.scale})`);
  for (const [x, y] of [[700, 250], [520, 420]]) {
    await page.mouse.move(content.x + x * content.scale, content.y + y * content.scale, { steps: 8 });
    await page.waitForTimeout(250);
    const e = await effectorAt(x, y);
    check(e !== null, `scaled: no effector near ${x},${y}`);
    const d = Math.hypot(e[0] - x, e[1] - y);
    results.scaled.effector.push(Math.round(d * 100) / 100);
    // A CSS pixel is 1/scale canvas pixels: the pointer's own rounding.
    check(d <= 3 + 1 / content.scale, `scaled: effector ${d.toFixed(2)} px from the pointer at ${x},${y}`);
  }
  await page.setViewportSize({ width: 1400, height: 860 });
  await page.waitForTimeout(200);

  stamp("2. V");
  // 2. V: the next solver, named in the HUD (its top-left panel changes) and by the app.
  const solver = () => page.evaluate(() => {
    const ik = window.ikchain.exports;
    ik.ik_solver();
    return new TextDecoder().decode(new Uint8Array(ik.memory.buffer, ik.ik_text(), ik.ik_text_len()));
  });
  const hud = () => page.evaluate(() =>
    Array.from(document.getElementById("ikchain").getContext("2d").getImageData(0, 0, 300, 30).data));
  const before = await solver();
  const hudBefore = await hud();
  await page.keyboard.press("v");
  await page.waitForTimeout(200);
  const after = await solver();
  results.solvers = [before, after];
  check(before === "gradient" && after === "ccd", `V: ${before} -> ${after}`);
  const hudAfter = await hud();
  check(hudAfter.some((v, k) => v !== hudBefore[k]), "V: the HUD's first line did not change");

  stamp("3. +");
  // 3. +: one more joint.
  const joints = () => page.evaluate(() => window.ikchain.exports.ik_joints());
  const j0 = await joints();
  await page.keyboard.press("+");
  await page.waitForTimeout(200);
  const j1 = await joints();
  results.joints = [j0, j1];
  check(j1 === j0 + 1, `+: ${j0} -> ${j1} joints`);

  stamp("4. P");
  // 4. P: a download whose PNG decodes to the canvas's size.
  const [download] = await Promise.all([page.waitForEvent("download", { timeout: 10000 }), page.keyboard.press("p")]);
  const file = path.join(out, download.suggestedFilename());
  await download.saveAs(file);
  const png = fs.readFileSync(file);
  check(png.subarray(0, 8).equals(Buffer.from([137, 80, 78, 71, 13, 10, 26, 10])), "P: not a PNG");
  const [pw, pngH] = [png.readUInt32BE(16), png.readUInt32BE(20)];
  const idat = [];
  for (let o = 8; o < png.length;) {
    const len = png.readUInt32BE(o);
    const type = png.toString("ascii", o + 4, o + 8);
    if (type === "IDAT") idat.push(png.subarray(o + 8, o + 8 + len));
    o += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  results.download = { name: download.suggestedFilename(), size: [pw, pngH] };
  check(pw === cw && pngH === ch && raw.length === pngH * (1 + pw * 4), "P: the PNG does not decode to the canvas");
  await page.screenshot({ path: path.join(out, "page.png") });

  stamp("4b.");
  // 4b. A chain file dropped on the page with an error: the command line's message, shown.
  const bad = process.env.IKCHAIN_BAD_FILE;
  if (bad) {
    const body = fs.readFileSync(bad, "utf8");
    await page.evaluate(([name, text]) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], name, { type: "text/plain" }));
      document.getElementById("stage").dispatchEvent(new DragEvent("drop", { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, [path.basename(bad), body]);
    await page.waitForFunction(() => document.getElementById("message").textContent.includes("chain"), null, { timeout: 5000 });
    results.drop_message = await page.evaluate(() => document.getElementById("message").textContent);
    // A good one loads.
    await page.evaluate(() => {
      const dt = new DataTransfer();
      dt.items.add(new File(["[chain]\nsegments = 7\nlength = 40\n"], "seven.toml"));
      document.getElementById("stage").dispatchEvent(new DragEvent("drop", { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await page.waitForFunction(() => window.ikchain.exports.ik_joints() === 7, null, { timeout: 5000 });
    results.dropped_joints = await joints();
    // A skeleton file starts the skeleton app (its bones counted).
    const skeleton = process.env.IKCHAIN_SKELETON_FILE;
    if (skeleton) {
      const text = fs.readFileSync(skeleton, "utf8");
      await page.evaluate(([name, text]) => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], name));
        document.getElementById("stage").dispatchEvent(new DragEvent("drop", { dataTransfer: dt, bubbles: true, cancelable: true }));
      }, [path.basename(skeleton), text]);
      await page.waitForFunction(() => document.getElementById("message").textContent.startsWith("loaded"), null, { timeout: 5000 });
      results.skeleton_bones = await joints();
      const [px, py] = client(500, 330);
      await page.mouse.move(px, py, { steps: 5 });
      await page.waitForTimeout(200);
      await page.screenshot({ path: path.join(out, "skeleton.png") });
    }
  }

  stamp("4c. controls");
  // 4c. The controls beside the canvas: each changes the app, and a key changes the control.
  const st = () => page.evaluate(() => window.ikchain.state());
  await page.selectOption("#solver", "dls");
  await page.waitForTimeout(150);
  let s = await st();
  check(s.solver === "dls", `select#solver dls: the app says ${s.solver}`);
  await page.evaluate(() => document.activeElement && document.activeElement.blur());
  await page.locator("#ikchain").focus();
  await page.keyboard.press("v");
  await page.waitForTimeout(400);
  s = await st();
  const shownSolver = await page.evaluate(() => document.getElementById("solver").value);
  check(s.solver === "jacobian-transpose" && shownSolver === s.solver,
        `V after dls: the app says ${s.solver}, select#solver ${shownSolver}`);
  await page.locator("#segments").fill("8");
  await page.locator("#segments").dispatchEvent("change");
  await page.waitForTimeout(150);
  s = await st();
  check(s.segments === 8 && s.lengths.length === 8 && s.angles_deg.length === 8,
        `input#segments 8: the app has ${s.segments}`);
  await page.locator("#tolerance").fill("0.5");
  await page.locator("#tolerance").dispatchEvent("change");
  await page.waitForTimeout(150);
  s = await st();
  check(s.tolerance === 0.5, `input#tolerance 0.5: the app's d is ${s.tolerance}`);
  await page.locator("#compare").check();
  await page.waitForTimeout(150);
  const comparing = (await st()).compare;
  await page.locator("#compare").uncheck();
  await page.waitForTimeout(150);
  s = await st();
  check(comparing === true && s.compare === false, `input#compare: ${comparing} then ${s.compare}`);
  check(s.size[0] === cw && s.size[1] === ch && s.target.length === 2 && s.base.length === 2,
        `state(): size ${s.size}, target ${s.target}, base ${s.base}`);
  // The selected joint's fields, the probe, the iteration limit, both toggles of two.
  const setField = async (id, v) => {
    await page.locator("#" + id).fill(String(v));
    await page.locator("#" + id).dispatchEvent("change");
    await page.waitForTimeout(120);
    return st();
  };
  const press = async (key) => {
    await page.evaluate(() => document.activeElement && document.activeElement.blur());
    await page.locator("#ikchain").focus();
    await page.keyboard.press(key);
    await page.waitForTimeout(250);
    return st();
  };
  const click = async (id) => { await page.locator("#" + id).click(); await page.waitForTimeout(150); return st(); };
  s = await click("joint-next");
  check(s.selected === 0 && s.joint !== null, `#joint-next: selected ${s.selected}`);
  s = await setField("joint-length", 150);
  check(s.joint.length === 150 && s.lengths[0] === 150, `#joint-length 150: ${s.joint.length}, lengths ${s.lengths}`);
  await page.locator("#joint-limits").check();
  await page.waitForTimeout(150);
  s = await st();
  check(s.joint.limits !== null, `#joint-limits on: ${JSON.stringify(s.joint)}`);
  await setField("joint-min", -30);
  s = await setField("joint-max", 40);
  check(s.joint.limits[0] === -30 && s.joint.limits[1] === 40, `limits -30..40: ${s.joint.limits}`);
  s = await setField("joint-stiffness", 2);
  check(s.joint.stiffness === 2, `#joint-stiffness 2: ${s.joint.stiffness}`);
  // A slide range on the selected segment (half to one and a half its length), then D off.
  await page.locator("#joint-slide").check();
  await page.waitForTimeout(150);
  s = await st();
  check(s.joint.slide !== null && s.joint.slide[0] === 75 && s.joint.slide[1] === 225,
        `#joint-slide on: ${JSON.stringify(s.joint)}`);
  await page.screenshot({ path: path.join(out, "page-slide.png") });
  s = await press("d");
  check(s.joint.slide === null, `D: the slide off again: ${JSON.stringify(s.joint)}`);
  // The manipulability ellipses: the checkbox, then Y off again.
  await page.locator("#manipulability").check();
  await page.waitForTimeout(150);
  s = await st();
  check(s.manipulability === true, `input#manipulability on: ${s.manipulability}`);
  await page.screenshot({ path: path.join(out, "page-manipulability.png") });
  s = await press("y");
  const shownManip = await page.evaluate(() => document.getElementById("manipulability").checked);
  check(s.manipulability === false && !shownManip, `Y: the ellipses off again: ${s.manipulability}`);
  // Obstacles: button#obstacle drops a circle at the pointer's last place on the canvas (pushed
  // off the bones), input#clearance sets the clearance, Delete over it removes it.
  s = await setField("clearance", 3);
  check(s.clearance === 3, `input#clearance 3: ${s.clearance}`);
  await page.mouse.move(...client(300, 150), { steps: 2 });
  await page.waitForTimeout(150);
  await page.locator("#obstacle").click();
  await page.waitForTimeout(200);
  s = await st();
  check(s.obstacles.length === 1 && s.obstacles[0].length === 3, `button#obstacle: ${JSON.stringify(s.obstacles)}`);
  // A clearance the pose does not keep is refused (the circle touches the chain's clearance).
  s = await setField("clearance", 40);
  check(s.clearance === 3, `input#clearance 40 refused: ${s.clearance}`);
  await page.screenshot({ path: path.join(out, "page-obstacle.png") });
  const [ox, oy] = s.obstacles[0];
  await page.mouse.move(...client(ox, oy), { steps: 2 });
  await page.waitForTimeout(150);
  s = await press("Delete");
  check(s.obstacles.length === 0, `Delete over the obstacle: ${JSON.stringify(s.obstacles)}`);
  s = await setField("clearance", 0);
  s = await setField("probe", 1.5);
  check(s.probe_deg === 1.5, `#probe 1.5: ${s.probe_deg}`);
  s = await setField("max-iterations", 50);
  check(s.max_iterations === 50, `#max-iterations 50: ${s.max_iterations}`);
  await page.selectOption("#mode", "classic");
  await page.waitForTimeout(150);
  s = await st();
  check(s.mode === "classic", `select#mode classic: ${s.mode}`);
  s = await press("m");
  await page.waitForTimeout(150);
  const shownMode = await page.evaluate(() => document.getElementById("mode").value);
  check(s.mode === "default" && shownMode === "default", `M after classic: ${s.mode}, select ${shownMode}`);
  await page.selectOption("#limit-mode", "soft");
  await page.waitForTimeout(150);
  check((await st()).limit_mode === "soft", "select#limit-mode soft");
  // The angle goal: A sets it, input#target-angle moves it, W turns it, the wheel turns it,
  // an empty field clears it.
  s = await press("a");
  check(s.target_angle !== null, `A: no angle goal (${s.target_angle})`);
  s = await setField("target-angle", 30);
  check(s.target_angle === 30, `input#target-angle 30: ${s.target_angle}`);
  s = await press("w");
  const shownAngle = await page.evaluate(() => document.getElementById("target-angle").value);
  check(s.target_angle === 35 && shownAngle === "35", `W after 30: ${s.target_angle}, field ${shownAngle}`);
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -100);
  await page.waitForTimeout(250);
  s = await st();
  check(s.target_angle === 30, `the wheel up after 35: ${s.target_angle}`);
  s = await setField("target-angle", "");
  check(s.target_angle === null, `an empty input#target-angle: ${s.target_angle}`);
  // B puts the active effector's pole at the pointer, the button "pole off" takes it away.
  await page.mouse.move(box.x + box.width * 0.7, box.y + box.height * 0.8);
  s = await press("b");
  check(Array.isArray(s.pole) && s.pole.length === 2, `B: no pole (${JSON.stringify(s.pole)})`);
  s = await click("pole-off");
  check(s.pole === null, `#pole-off: ${JSON.stringify(s.pole)}`);
  s = await click("landscape");
  check(s.landscape === true, `#landscape: ${s.landscape}`);
  s = await press("e");
  await page.waitForTimeout(150);
  const pressedLandscape = await page.evaluate(() => document.getElementById("landscape").getAttribute("aria-pressed"));
  check(s.landscape === false && pressedLandscape === "false", `E after the button: ${s.landscape}, ${pressedLandscape}`);
  // A solve that moves, to step through (an edit leaves none): effector 1 made active (the
  // skeleton's key), the pointer moved, the pose reset by its button.
  await press("1");
  await page.mouse.move(...client(560, 300), { steps: 4 });
  await page.waitForTimeout(200);
  s = await click("reset");
  await page.waitForTimeout(200);
  s = await click("step-next");
  check(s.stepping !== null, `#step-next: stepping ${s.stepping}, "${await page.textContent("#message")}"`);
  s = await click("step-leave");
  check(s.stepping === null, `#step-leave: stepping ${s.stepping}`);
  s = await click("pause");
  check(s.paused === true, "#pause pauses");
  s = await press(" ");
  check(s.paused === false, "Space after #pause resumes");
  s = await click("hud");
  check(s.hud === false, "#hud hides the HUD");
  s = await press("u");
  check(s.hud === true, "U after #hud shows it");
  results.controls = { solver: s.solver, segments: s.segments, tolerance: s.tolerance, joint: s.joint };
  await page.evaluate(() => document.activeElement && document.activeElement.blur());

  stamp("4d. examples");
  // 4d. Every file under examples/ is in select#example, loads, and a script plays: its frame
  // moves on while the pointer stays still; "none" gives the pointer back.
  await open("");
  const listed = await page.evaluate(() =>
    [...document.querySelectorAll("#example option")].map((o) => o.value).filter((v) => v));
  const expected = JSON.parse(process.env.IKCHAIN_EXAMPLES || "[]");
  check(JSON.stringify(listed) === JSON.stringify(expected),
        `select#example lists ${listed.join(", ")}; examples/ holds ${expected.join(", ")}`);
  for (const name of listed) {
    await page.selectOption("#example", name);
    await page.waitForTimeout(120);
    const a = await st();
    await page.waitForTimeout(250);
    const b = await st();
    check(a.example === name && b.example === name, `example ${name}: state().example ${a.example}`);
    check(b.size[0] > 0 && b.segments > 0, `example ${name}: size ${b.size}, ${b.segments} bones`);
    const plays = a.frame !== null;
    // A script of one frame holds it (frame 0); any other moves on.
    check(!plays || b.frame !== a.frame || (a.frame === 0 && b.frame === 0),
          `example ${name}: frame ${a.frame} then ${b.frame}`);
  }
  check(errors.length === 0, "examples: page errors: " + errors.join("; "));
  await page.selectOption("#example", "");
  await page.waitForTimeout(150);
  s = await st();
  check(s.example === null && s.frame === null, `example none: ${s.example}, frame ${s.frame}`);
  results.examples = listed.length;

  stamp("4e. links");
  // 4e. "Copy link" puts the scene in the fragment; a fresh page opened with it draws the same
  // scene layer, byte for byte, paused. The copy and the drawing happen in one task, so no
  // frame comes between them.
  const copyAndDraw = () => page.evaluate(([base64]) => {
    const b64 = eval(base64);
    document.getElementById("copy-link").click();
    const ik = window.ikchain.exports;
    ik.ik_draw_scene();
    const [w, h] = window.ikchain.size;
    return [location.hash, b64(new Uint8Array(ik.memory.buffer, ik.ik_pixels(), w * h * 4))];
  }, [base64]);
  const sceneNow = () => page.evaluate(([base64]) => {
    const b64 = eval(base64);
    const ik = window.ikchain.exports;
    ik.ik_draw_scene();
    const [w, h] = window.ikchain.size;
    return b64(new Uint8Array(ik.memory.buffer, ik.ik_pixels(), w * h * 4));
  }, [base64]);
  const links = {};
  for (const example of ["", "two-arms.toml"]) {
    await open("");
    if (example) {
      await page.selectOption("#example", example);
      await page.waitForTimeout(800);
    } else {
      for (let k = 0; k < 20; k++) {
        await page.mouse.move(...client(400 + 12 * k, 200 + 5 * k));
        await page.waitForTimeout(20);
      }
    }
    const [hash, before] = await copyAndDraw();
    check(hash.startsWith("#ik1.") && hash.length - 1 <= 2000,
          `copy link (${example || "default chain"}): a fragment of ${hash.length - 1} characters`);
    await open("", hash);
    await page.waitForTimeout(300);
    const after = await sceneNow();
    const s2 = await st();
    check(after === before, `link (${example || "default chain"}): the fresh page's scene layer differs`);
    check(s2.example === (example || null), `link: state().example ${s2.example}`);
    links[example || "default"] = hash.length - 1;
  }
  for (const [fragment, says] of [["#ik1.@@@", "damaged"], ["#ik9.AAAA", "newer"], ["#hello", "no ikchain link"]]) {
    await open("", fragment);
    await page.waitForTimeout(150);
    const m = await page.textContent("#message");
    s = await st();
    check(m.includes(says) && s.segments === 5 && s.example === null,
          `fragment ${fragment}: #message "${m}", ${s.segments} segments`);
  }
  check(errors.length === 0, "links: page errors: " + errors.join("; "));
  results.links = links;

  stamp("4f. touch");
  // 4f. Touch: one finger drags the target; two fingers drag the base by their mean movement.
  await open("");
  const touch = (type, id, x, y) => page.evaluate(([type, id, x, y]) => {
    const c = document.getElementById("ikchain");
    c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: "touch", isPrimary: id === 1,
      clientX: x, clientY: y, buttons: type === "pointerup" ? 0 : 1, bubbles: true, cancelable: true }));
  }, [type, id, x, y]);
  await touch("pointerdown", 1, ...client(500, 300));
  for (let k = 1; k <= 5; k++) {
    await touch("pointermove", 1, ...client(500 + 20 * k, 300 - 10 * k));
    await page.waitForTimeout(40);
  }
  await page.waitForTimeout(200);
  s = await st();
  check(Math.abs(s.target[0] - 600) < 2 && Math.abs(s.target[1] - 250) < 2,
        `one finger to (600, 250): the target is at ${s.target}`);
  const base0 = s.base;
  await touch("pointerdown", 2, ...client(700, 400));
  await page.waitForTimeout(60);
  for (let k = 1; k <= 5; k++) {
    await touch("pointermove", 1, ...client(600 + 10 * k, 250 + 6 * k));
    await touch("pointermove", 2, ...client(700 + 10 * k, 400 + 6 * k));
    await page.waitForTimeout(40);
  }
  await page.waitForTimeout(200);
  s = await st();
  check(Math.abs(s.base[0] - base0[0] - 50) < 2 && Math.abs(s.base[1] - base0[1] - 30) < 2,
        `two fingers moved by (50, 30): the base went from ${base0} to ${s.base}`);
  await touch("pointerup", 2, ...client(750, 430));
  await touch("pointerup", 1, ...client(650, 280));
  results.touch = { target: s.target, base: [base0, s.base] };

  stamp("4g. GIF");
  // 4g. "GIF" renders the selected example whole into a GIF in the page, with a progress bar,
  // and downloads it by itself; the test compares it with `ikchain render`'s (tests/it/web.rs).
  await open("");
  await page.selectOption("#example", "figure-eight.toml");
  await page.waitForTimeout(200);
  const gifStart = Date.now();
  const [gifDownload] = await Promise.all([
    page.waitForEvent("download", { timeout: 60000 }),
    page.locator("#gif").click(),
  ]);
  const gifFile = path.join(out, "page.gif");
  await gifDownload.saveAs(gifFile);
  results.gif = { name: gifDownload.suggestedFilename(), bytes: fs.statSync(gifFile).size,
                  seconds: (Date.now() - gifStart) / 1000 };
  check(results.gif.name === "figure-eight.gif", `the GIF's name: ${results.gif.name}`);
  check(errors.length === 0, "GIF: page errors: " + errors.join("; "));

  stamp("4h. bench");
  // 4h. "Bench": every solver's row in table#bench-table as it ends (first cell the --solver
  // name), `data-done` within 60 s, the page at 50 fps or more meanwhile, the plot drawn.
  await open("");
  await page.locator("#bench").click();
  await page.waitForSelector("#bench-table[data-done]", { timeout: 60000 });
  const bench = await page.evaluate(() => {
    const t = document.getElementById("bench-table");
    return { names: [...document.querySelectorAll("#solver option")].map((o) => o.value),
             rows: [...t.tBodies[0].rows].map((r) => [...r.cells].map((c) => c.textContent)),
             seconds: parseFloat(t.getAttribute("data-done")), fps: parseFloat(t.getAttribute("data-fps")),
             plot: !document.getElementById("bench-plot").hidden };
  });
  check(JSON.stringify(bench.rows.map((r) => r[0])) === JSON.stringify(bench.names) && bench.rows.length === 8,
        `table#bench-table: ${bench.rows.map((r) => r[0]).join(", ")}`);
  check(bench.seconds <= 60 && bench.fps >= 50 && bench.plot,
        `bench: ${bench.seconds} s, the page at ${bench.fps} fps, plot ${bench.plot}`);
  check(errors.length === 0, "bench: page errors: " + errors.join("; "));
  results.bench = bench;

  stamp("5. The same");
  // 5. The same pixels as native: the fixed inputs played into a page without its animation
  // loop, then its scene layer against the native app's.
  await open("manual");
  const inputs = JSON.parse(fs.readFileSync(process.env.IKCHAIN_INPUTS, "utf8"));
  const scene = Buffer.from(await page.evaluate(([inputs, base64]) => {
    const b64 = eval(base64);
    const ik = window.ikchain.exports;
    for (const f of inputs) {
      for (const k of f.keys) ik.ik_key(k);
      ik.ik_frame(f.x, f.y, 1, 0, 0, f.time);
    }
    ik.ik_draw_scene();
    const [w, h] = window.ikchain.size;
    return b64(new Uint8Array(ik.memory.buffer, ik.ik_pixels(), w * h * 4));
  }, [inputs, base64]), "base64");
  const reference = fs.readFileSync(process.env.IKCHAIN_REFERENCE);
  check(scene.length === reference.length, `scene layer: ${scene.length} bytes, native ${reference.length}`);
  let [differing, largest] = [0, 0];
  for (let k = 0; k < scene.length; k++) {
    const d = Math.abs(scene[k] - reference[k]);
    if (d > 0) differing++;
    if (d > largest) largest = d;
  }
  results.same_pixels = { differing_bytes: differing, largest_difference: largest };
  const allowed = parseInt(process.env.IKCHAIN_MAX_DIFF || "0", 10);
  check(largest <= allowed, `scene layer differs from native by up to ${largest} (allowed ${allowed}) in ${differing} bytes`);

  stamp("5b.");
  // 5b. C: a recording, downloaded; its scene layer at the last recorded frame is kept, for
  // `ikchain render` to replay (compared by tests/it/web.rs).
  await open("manual");
  const recorded = Buffer.from(await page.evaluate((base64) => {
    const b64 = eval(base64);
    const ik = window.ikchain.exports;
    const c = 256 + "c".codePointAt(0);
    ik.ik_frame(640, 300, 1, 0, 0, 1);
    ik.ik_key(c);
    for (let k = 0; k < 40; k++) {
      const a = k * 0.07;
      ik.ik_frame(640 + 220 * Math.cos(a), 360 + 160 * Math.sin(2 * a), 1, 0, 0, 1 + (k + 1) / 60);
    }
    ik.ik_draw_scene();
    const [w, h] = window.ikchain.size;
    const px = b64(new Uint8Array(ik.memory.buffer, ik.ik_pixels(), w * h * 4));
    ik.ik_key(c);
    return px;
  }, base64), "base64");
  fs.writeFileSync(path.join(out, "recorded.rgba"), recorded);
  const [recording] = await Promise.all([
    page.waitForEvent("download", { timeout: 10000 }),
    page.evaluate(() => window.ikchain.frame(2000)),
  ]);
  await recording.saveAs(path.join(out, "recording.toml"));
  results.recording = recording.suggestedFilename();

  stamp("5c.");
  await screens({ browser, url, page, open, fitIn, check, errors, results, out, stamp });
  stamp("5d.");
  // 5d. Without WebAssembly the page says so.
  const bare = await context.newPage();
  await bare.addInitScript(() => { delete window.WebAssembly; });
  await bare.goto(url);
  results.no_wasm = await bare.evaluate(() => document.getElementById("message").textContent);
  check(results.no_wasm.includes("no WebAssembly"), `without WebAssembly: "${results.no_wasm}"`);
  await bare.close();

  stamp("6. The frame");
  // 6. The frame time at 100 segments, 1280x720 (reported, not judged here: a benchmark).
  await open("manual");
  results.frame_ms_100_segments = await page.evaluate(() => {
    const ik = window.ikchain.exports;
    const text = "[chain]\nsegments = 100\nlength = 3\n";
    window.ikchain.load("bench.toml", new TextEncoder().encode(text));
    const c = document.getElementById("ikchain");
    const ctx = c.getContext("2d");
    const [w, h] = window.ikchain.size;
    const times = [];
    for (let k = 0; k < 600; k++) {
      const a = k * 0.02;
      const t0 = performance.now();
      ik.ik_frame(640 + 200 * Math.cos(a), 360 + 200 * Math.sin(a), 1, 0, 0, 1 + k / 60);
      const px = new Uint8ClampedArray(ik.memory.buffer, ik.ik_pixels(), w * h * 4);
      ctx.putImageData(new ImageData(px, w, h), 0, 0);
      times.push(performance.now() - t0);
    }
    times.sort((a, b) => a - b);
    return { median: times[300], p90: times[540] };
  });
  results.wasm_bytes = (await (await fetch(new URL("ikchain.wasm", url))).arrayBuffer()).byteLength;
  check(errors.length === 0, "page errors: " + errors.join("; "));
  console.log(JSON.stringify(results));
} finally {
  await browser.close();
}
