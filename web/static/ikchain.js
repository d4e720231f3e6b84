// ikchain's page: loads ikchain.wasm (the app and renderer, compiled from Rust), feeds it the
// pointer, the keys and each animation frame's time, and copies its pixels into the canvas.
// Screenshots (P) and recordings (C) become downloads; a dropped file is loaded by the app.
// No network access after the page and the module are served; no framework, no bundler.
"use strict";

(function () {
  const canvas = document.getElementById("ikchain");
  const message = document.getElementById("message");
  const say = (text, isError) => {
    message.textContent = text;
    message.style.color = isError ? "#ff6b6b" : "#ffb040";
  };

  if (typeof WebAssembly !== "object" || typeof WebAssembly.instantiate !== "function") {
    say("This browser has no WebAssembly, which ikchain needs to run here.", true);
    return;
  }

  // ?size=WxH: the canvas's size in the app's pixels (default 1280x720).
  const params = new URLSearchParams(location.search);
  let [w, h] = [1280, 720];
  const m = /^(\d{1,5})x(\d{1,5})$/.exec(params.get("size") || "");
  if (m) {
    [w, h] = [parseInt(m[1], 10), parseInt(m[2], 10)];
  }
  canvas.width = w;
  canvas.height = h;
  const ctx = canvas.getContext("2d");

  // Keys as the app knows them (see web/src/lib.rs, key_of).
  const special = { Tab: 1, ArrowUp: 2, ArrowDown: 3, ArrowLeft: 4, ArrowRight: 5, " ": 6,
                    Escape: 7, F1: 8, Backspace: 9, Delete: 10 };
  const keyCode = (e) => {
    if (e.key in special) return special[e.key];
    if (e.key.length === 1) return 256 + e.key.toLowerCase().codePointAt(0);
    return 0;
  };

  const state = { x: 0, y: 0, inside: 0, buttons: 0, shift: 0 };
  // Pointer positions in canvas pixels, whatever CSS scaled the canvas to.
  const toCanvas = (e) => {
    const r = canvas.getBoundingClientRect();
    // object-fit: contain leaves bars; the drawn area is the canvas's shape, centred.
    const scale = Math.min(r.width / w, r.height / h);
    const ox = r.left + (r.width - w * scale) / 2;
    const oy = r.top + (r.height - h * scale) / 2;
    return [(e.clientX - ox) / scale, (e.clientY - oy) / scale];
  };
  const track = (e) => {
    [state.x, state.y] = toCanvas(e);
    state.inside = state.x >= 0 && state.y >= 0 && state.x < w && state.y < h ? 1 : 0;
    state.shift = e.shiftKey ? 1 : 0;
  };

  fetch("ikchain.wasm")
    .then((r) => {
      if (!r.ok) throw new Error("ikchain.wasm: " + r.status + " " + r.statusText);
      return r.arrayBuffer();
    })
    .then((bytes) => WebAssembly.instantiate(bytes, { env: { now: () => performance.now() } }))
    .then(({ instance }) => start(instance.exports))
    .catch((e) => say("ikchain could not start: " + e.message, true));

  function start(ik) {
    if (!ik.ik_start(w, h)) {
      say("ikchain could not start at " + w + "x" + h + " (sides from 1 to 16384).", true);
      return;
    }
    // The clock's resolution: browsers round performance.now() (5 to 100 µs), coarser than
    // a solve, so the panel shows means over the last frames and says so.
    let tick = Infinity;
    for (let i = 0; i < 20; i++) {
      const a = performance.now();
      let b = a;
      while (b === a) b = performance.now();
      tick = Math.min(tick, b - a);
    }
    ik.ik_set_clock_resolution(Math.round(tick * 1000 * 10) / 10);
    const decoder = new TextDecoder();
    const text = () => decoder.decode(new Uint8Array(ik.memory.buffer, ik.ik_text(), ik.ik_text_len()));
    const bytesAt = (ptr, len) => new Uint8Array(ik.memory.buffer, ptr, len).slice();

    // Pointers: a mouse, a pen or one finger move the target (a press on a skeleton's
    // effector drags it, lifting pins it, as the mouse does); two fingers drag the base
    // (the app's right button, at the base's start plus the fingers' mean movement).
    const touches = new Map();
    let twoFinger = null;
    const mean = () => {
      const ps = [...touches.values()];
      return [ps.reduce((a, p) => a + p[0], 0) / ps.length, ps.reduce((a, p) => a + p[1], 0) / ps.length];
    };
    const onPointer = (e) => {
      if (e.pointerType !== "touch") {
        track(e);
        state.buttons = e.buttons & 3;
        return;
      }
      if (e.type === "pointerup" || e.type === "pointercancel") touches.delete(e.pointerId);
      else touches.set(e.pointerId, toCanvas(e));
      if (touches.size >= 2) {
        const [mx, my] = mean();
        if (!twoFinger) twoFinger = { base: appState().base, mx, my };
        [state.x, state.y] = [twoFinger.base[0] + mx - twoFinger.mx, twoFinger.base[1] + my - twoFinger.my];
        state.inside = 1;
        state.buttons = 2;
      } else if (touches.size === 1 && !twoFinger) {
        [state.x, state.y] = [...touches.values()][0];
        state.inside = state.x >= 0 && state.y >= 0 && state.x < w && state.y < h ? 1 : 0;
        state.buttons = 1;
      } else {
        // The last finger lifted (or one of two: the base stays where the two left it).
        state.buttons = 0;
        if (touches.size === 0) twoFinger = null;
      }
    };
    canvas.addEventListener("pointermove", onPointer);
    canvas.addEventListener("pointerdown", (e) => {
      if (e.pointerType === "touch") {
        try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer */ }
      }
      onPointer(e);
      canvas.focus();
      e.preventDefault();
    });
    window.addEventListener("pointerup", onPointer);
    window.addEventListener("pointercancel", onPointer);
    canvas.addEventListener("pointerleave", (e) => { if (e.pointerType !== "touch") state.inside = 0; });
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    // The wheel turns the active effector's angle goal (A sets one).
    canvas.addEventListener("wheel", (e) => {
      if (e.deltaY === 0) return;
      ik.ik_wheel(e.deltaY < 0 ? 1 : -1);
      e.preventDefault();
    }, { passive: false });
    window.addEventListener("keydown", (e) => {
      state.shift = e.shiftKey ? 1 : 0;
      // Typing into a field or choosing in a list is not the app's.
      const t = e.target;
      if (t instanceof HTMLInputElement || t instanceof HTMLSelectElement) return;
      const code = keyCode(e);
      if (code) {
        ik.ik_key(code);
        e.preventDefault();
      }
    });
    window.addEventListener("keyup", (e) => { state.shift = e.shiftKey ? 1 : 0; });

    // Drag and drop: the file's bytes and name into the module, which loads it.
    const stage = document.getElementById("stage");
    stage.addEventListener("dragover", (e) => { e.preventDefault(); stage.classList.add("drop"); });
    stage.addEventListener("dragleave", () => stage.classList.remove("drop"));
    stage.addEventListener("drop", (e) => {
      e.preventDefault();
      stage.classList.remove("drop");
      const file = e.dataTransfer.files[0];
      if (file) file.arrayBuffer().then((buf) => load(file.name, new Uint8Array(buf)));
    });
    function load(name, data) {
      const nameBytes = new TextEncoder().encode(name);
      new Uint8Array(ik.memory.buffer, ik.ik_inbox_name(nameBytes.length), nameBytes.length).set(nameBytes);
      new Uint8Array(ik.memory.buffer, ik.ik_inbox(data.length), data.length).set(data);
      if (ik.ik_load()) say("loaded " + name, false);
      else say(text(), true);
      syncSize();
    }
    // A script plays on its own canvas: the page's follows the app's size.
    function syncSize() {
      const [nw, nh] = [ik.ik_width(), ik.ik_height()];
      if (nw === w && nh === h) return;
      [w, h] = [nw, nh];
      window.ikchain.size = [w, h];
      fitOutput();
    }
    // Sharp on every screen: frames are drawn at the size the canvas is shown, in device
    // pixels (its CSS size times devicePixelRatio), never below the app's own size. The app
    // keeps its canvas and coordinates; its panels are scaled with the picture.
    function fitOutput() {
      const r = canvas.getBoundingClientRect();
      const fit = Math.min(r.width / w, r.height / h);
      const s = Math.max(1, (window.devicePixelRatio || 1) * (fit > 0 ? fit : 1));
      let [ow, oh] = [Math.round(w * s), Math.round(h * s)];
      if (!ik.ik_set_output(ow, oh)) {
        [ow, oh] = [w, h];
        ik.ik_set_output(w, h);
      }
      if (canvas.width !== ow || canvas.height !== oh) [canvas.width, canvas.height] = [ow, oh];
    }
    fitOutput();
    if (typeof ResizeObserver === "function") new ResizeObserver(fitOutput).observe(canvas);
    // A zoom or a move to another screen changes devicePixelRatio (and fires resize).
    window.addEventListener("resize", fitOutput);

    function download(name, bytes) {
      const type = name.endsWith(".png") ? "image/png" : name.endsWith(".gif") ? "image/gif" : "text/plain";
      const url = URL.createObjectURL(new Blob([bytes], { type }));
      const a = document.createElement("a");
      a.href = url;
      a.download = name;
      document.body.appendChild(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    }

    // The controls beside the canvas: each does what its key does (web/src/lib.rs), and
    // shows the app's state, which keys change too.
    const appState = () => { ik.ik_state(); return JSON.parse(text()); };
    ik.ik_solver_names();
    const solverNames = text().split(",");
    const controls = {
      solver: document.getElementById("solver"),
      segments: document.getElementById("segments"),
      tolerance: document.getElementById("tolerance"),
      compare: document.getElementById("compare"),
      example: document.getElementById("example"),
    };
    // Every file under examples/, built into the module by web/build.sh.
    const exampleCount = ik.ik_examples();
    const exampleNames = exampleCount ? text().split("\n") : [];
    for (const name of exampleNames) {
      const o = document.createElement("option");
      o.value = name;
      o.textContent = name;
      controls.example.appendChild(o);
    }
    function loadExample(name) {
      const i = exampleNames.indexOf(name);
      if (i < 0) {
        ik.ik_leave_example();
        return false;
      }
      const ok = ik.ik_load_example(i);
      if (ok) say("playing " + name, false);
      else say(text(), true);
      syncSize();
      return !!ok;
    }
    controls.example.addEventListener("change", () => loadExample(controls.example.value));

    // Links: "Copy link" writes the scene into the URL's fragment (and the clipboard, if the
    // browser lets it); a page opened with a fragment shows that scene, paused.
    let ownHash = "";
    function openLink(fragment) {
      const bytes = new TextEncoder().encode(fragment);
      new Uint8Array(ik.memory.buffer, ik.ik_inbox(bytes.length), bytes.length).set(bytes);
      const ok = ik.ik_open_link();
      if (ok) say("opened the link: paused (Space goes on)", false);
      else say(text() + " (showing the default chain)", true);
      syncSize();
      return !!ok;
    }
    document.getElementById("copy-link").addEventListener("click", () => {
      ik.ik_link();
      ownHash = text();
      location.hash = ownHash;
      const done = () => say("link copied: it opens this scene, paused", false);
      const refused = () => say("the link is in the address bar (the clipboard was not available)", false);
      try {
        if (navigator.clipboard && window.isSecureContext) {
          navigator.clipboard.writeText(location.href).then(done, refused);
        } else refused();
      } catch (e) {
        refused();
      }
    });
    // "GIF": the selected example rendered whole, as `ikchain render` renders it (the same
    // frames and GIF encoder, compiled in), a few frames per task so the page stays live; the
    // download starts by itself at the end.
    const gifButton = document.getElementById("gif");
    const gifProgress = document.getElementById("gif-progress");
    gifButton.addEventListener("click", () => {
      const n = ik.ik_gif_start(exampleNames.indexOf(controls.example.value));
      if (!n) {
        say(text(), true);
        return;
      }
      gifButton.disabled = true;
      gifProgress.hidden = false;
      gifProgress.value = 0;
      const tick = () => {
        const done = ik.ik_gif_step(4);
        if (!done) {
          say(text(), true);
        } else {
          gifProgress.value = done / n;
          say("GIF: " + done + " of " + n + " frames", false);
          if (done < n) {
            setTimeout(tick, 0);
            return;
          }
          say("GIF: " + n + " frames, downloaded", false);
        }
        gifButton.disabled = false;
        gifProgress.hidden = true;
      };
      setTimeout(tick, 0);
    });
    // "Bench": the bench in a Web Worker (bench-worker.js); a row per solver as it ends, then
    // `data-done` on the table and the convergence plot, drawn by this module's renderer.
    const benchButton = document.getElementById("bench");
    const benchTable = document.getElementById("bench-table");
    const benchPlot = document.getElementById("bench-plot");
    benchButton.addEventListener("click", () => {
      benchButton.disabled = true;
      benchTable.removeAttribute("data-done");
      const body = benchTable.tBodies[0];
      body.replaceChildren();
      const worker = new Worker("bench-worker.js");
      const started = performance.now();
      const framesBefore = frameCount;
      worker.onmessage = (e) => {
        const m = e.data;
        if (m.error) {
          say("bench: " + m.error, true);
          benchButton.disabled = false;
          worker.terminate();
          return;
        }
        if (m.row) {
          const r = m.row;
          const tr = body.insertRow();
          for (const v of [r.solver, (100 * r.success).toFixed(1) + "%", r.mean_iterations.toFixed(1),
                           r.median_us.toFixed(2)]) tr.insertCell().textContent = v;
          const t = Float64Array.from(r.trace);
          new Float64Array(ik.memory.buffer, ik.ik_bench_trace_in(m.index, t.length), t.length).set(t);
          say("bench: " + r.solver + " done", false);
          return;
        }
        if (m.done) {
          worker.terminate();
          const seconds = (performance.now() - started) / 1000;
          benchTable.setAttribute("data-done", seconds.toFixed(1));
          // The page's own frame rate while the worker ran.
          benchTable.setAttribute("data-fps", ((frameCount - framesBefore) / seconds).toFixed(1));
          const [pw, ph] = [benchPlot.width, benchPlot.height];
          const ptr = ik.ik_bench_plot(pw, ph);
          if (ptr) {
            benchPlot.getContext("2d").putImageData(
              new ImageData(new Uint8ClampedArray(ik.memory.buffer, ptr, pw * ph * 4).slice(), pw, ph), 0, 0);
            benchPlot.hidden = false;
          }
          say("bench: every solver done in " + benchTable.getAttribute("data-done") + " s", false);
          benchButton.disabled = false;
        }
      };
      worker.onerror = (e) => { say("bench: " + e.message, true); benchButton.disabled = false; };
      worker.postMessage({ count: 200 });
      say("bench: running in a worker…", false);
    });
    window.addEventListener("hashchange", () => {
      const f = location.hash.slice(1);
      if (f && f !== ownHash) openLink(f);
    });
    for (const name of solverNames) {
      const o = document.createElement("option");
      o.value = name;
      o.textContent = name;
      controls.solver.appendChild(o);
    }
    const byId = (id) => document.getElementById(id);
    Object.assign(controls, {
      mode: byId("mode"), limitMode: byId("limit-mode"), probe: byId("probe"),
      maxIterations: byId("max-iterations"), jointLength: byId("joint-length"),
      jointLimits: byId("joint-limits"), jointMin: byId("joint-min"), jointMax: byId("joint-max"),
      jointStiffness: byId("joint-stiffness"), jointName: byId("joint-name"),
      jointSlide: byId("joint-slide"), jointSlideRange: byId("joint-slide-range"),
      manipulability: byId("manipulability"),
      clearance: byId("clearance"), obstacleCount: byId("obstacle-count"),
      targetAngle: byId("target-angle"),
    });
    // The one table (ikchain::app::BINDINGS): each control's key and action. Controls that are
    // form fields get the key as their tooltip; the rest become buttons doing the key's action.
    ik.ik_controls();
    const table = JSON.parse(text());
    const binding = Object.fromEntries(table.map((c) => [c.id, c]));
    const act = (id) => ik.ik_act(binding[id].index);
    const buttonGroups = { "joint-next": "joint-buttons", "joint-prev": "joint-buttons",
                           "obstacle": "obstacle-buttons", "obstacle-remove": "obstacle-buttons" };
    for (const c of table) {
      const el = byId(c.id);
      if (el) {
        const tip = "key: " + c.key + (c.help ? " (" + c.help + ")" : "");
        (el.closest("label") || el).title = tip;
        continue;
      }
      const bt = document.createElement("button");
      bt.type = "button";
      bt.id = c.id;
      bt.textContent = c.label;
      bt.title = "key: " + c.key + (c.help ? " (" + c.help + ")" : "");
      bt.addEventListener("click", () => act(c.id));
      byId(buttonGroups[c.id] || "view-buttons").appendChild(bt);
    }
    const number = (el, f) => el.addEventListener("change", () => {
      const v = parseFloat(el.value);
      if (Number.isFinite(v)) f(v);
    });
    controls.solver.addEventListener("change", () => {
      ik.ik_set_solver(solverNames.indexOf(controls.solver.value));
    });
    number(controls.segments, (n) => { if (n >= 1) ik.ik_set_segments(Math.round(n)); });
    number(controls.clearance, (v) => ik.ik_set_clearance(v));
    number(controls.tolerance, (d) => ik.ik_set_tolerance(d));
    number(controls.probe, (g) => ik.ik_set_probe(g));
    number(controls.maxIterations, (n) => ik.ik_set_max_iterations(Math.max(1, Math.round(n))));
    controls.compare.addEventListener("change", () => ik.ik_set_compare(controls.compare.checked ? 1 : 0));
    // A choice between two is the key that toggles them, when it differs.
    controls.mode.addEventListener("change", () => {
      if (appState().mode !== controls.mode.value) act("mode");
    });
    controls.limitMode.addEventListener("change", () => {
      if (appState().limit_mode !== controls.limitMode.value) act("limit-mode");
    });
    // The active effector's angle goal: a number sets it, an empty field clears it.
    controls.targetAngle.addEventListener("change", () => {
      const v = parseFloat(controls.targetAngle.value);
      if (Number.isFinite(v)) ik.ik_set_target_angle(1, v);
      else if (controls.targetAngle.value.trim() === "") ik.ik_set_target_angle(0, 0);
    });
    number(controls.jointLength, (v) => ik.ik_set_joint_length(v));
    number(controls.jointStiffness, (v) => ik.ik_set_joint_stiffness(v));
    controls.jointLimits.addEventListener("change", () => act("joint-limits"));
    controls.jointSlide.addEventListener("change", () => act("joint-slide"));
    controls.manipulability.addEventListener("change", () => act("manipulability"));
    // The bound typed in wins: the other follows it where they would cross.
    const setLimits = (typed) => {
      let [a, b] = [parseFloat(controls.jointMin.value), parseFloat(controls.jointMax.value)];
      if (!Number.isFinite(a) || !Number.isFinite(b)) return;
      if (a > b) {
        if (typed === "min") b = a;
        else a = b;
      }
      ik.ik_set_joint_limits(1, a, b);
    };
    controls.jointMin.addEventListener("change", () => setLimits("min"));
    controls.jointMax.addEventListener("change", () => setLimits("max"));
    function showState() {
      const s = appState();
      const idle = (c) => document.activeElement !== c;
      const put = (c, v) => { if (idle(c)) c.value = v; };
      put(controls.solver, s.solver);
      put(controls.segments, s.segments);
      put(controls.tolerance, s.tolerance);
      put(controls.probe, s.probe_deg);
      put(controls.maxIterations, s.max_iterations);
      put(controls.targetAngle, s.target_angle === null ? "" : s.target_angle);
      put(controls.mode, s.mode);
      put(controls.limitMode, s.limit_mode);
      controls.compare.checked = s.compare;
      controls.manipulability.checked = s.manipulability;
      if (document.activeElement !== controls.clearance) controls.clearance.value = s.clearance;
      const n = s.obstacles.length;
      controls.obstacleCount.textContent = n === 0
        ? "no obstacles: O adds one at the pointer, a drag moves it"
        : n + (n === 1 ? " obstacle" : " obstacles") + ": drag to move (the rim resizes), Delete removes";
      put(controls.example, s.example === null ? "" : s.example);
      const j = s.joint;
      for (const c of [controls.jointLength, controls.jointLimits, controls.jointStiffness, controls.jointSlide]) c.disabled = !j;
      controls.jointMin.disabled = controls.jointMax.disabled = !(j && j.limits);
      controls.jointName.textContent = j ? "joint " + s.selected : "no joint selected (click one, or Tab)";
      if (j) {
        put(controls.jointLength, j.length);
        put(controls.jointStiffness, j.stiffness);
        controls.jointLimits.checked = !!j.limits;
        controls.jointSlide.checked = !!j.slide;
        controls.jointSlideRange.textContent = j.slide ? j.slide[0].toFixed(1) + " to " + j.slide[1].toFixed(1) + " px" : "";
        if (j.limits) {
          put(controls.jointMin, j.limits[0]);
          put(controls.jointMax, j.limits[1]);
        }
      }
      const pressed = { pause: s.paused, hud: s.hud, landscape: s.landscape, record: s.recording };
      for (const [id, on] of Object.entries(pressed)) if (byId(id)) byId(id).setAttribute("aria-pressed", on);
      for (const id of ["step-prev", "step-leave"]) if (byId(id)) byId(id).disabled = s.stepping === null;
    }

    // The page's own hooks, for its test and for the curious: the module and a frame timer.
    const timing = { frames: [] };
    let frameCount = 0;
    window.ikchain = { exports: ik, load, loadExample, openLink, examples: exampleNames, timing,
                       size: [w, h], frame: (t) => frame(t, true), state: appState };
    let shown = 0;

    // ?manual: no animation loop; the page's test calls window.ikchain.frame(t) itself.
    const manual = params.has("manual");

    function frame(t, once) {
      const t0 = performance.now();
      const flags = ik.ik_frame(state.x, state.y, state.inside, state.buttons, state.shift, t / 1000);
      const [ow, oh] = [ik.ik_out_width(), ik.ik_out_height()];
      if (canvas.width !== ow || canvas.height !== oh) [canvas.width, canvas.height] = [ow, oh];
      const pixels = new Uint8ClampedArray(ik.memory.buffer, ik.ik_pixels(), ow * oh * 4);
      ctx.putImageData(new ImageData(pixels, ow, oh), 0, 0);
      timing.frames.push(performance.now() - t0);
      frameCount++;
      // Milliseconds from the page's load (its time origin) to the first frame drawn.
      if (timing.firstFrame === undefined) timing.firstFrame = performance.now();
      if (timing.frames.length > 2000) timing.frames.shift();
      // The controls follow the app a few times a second (keys change it too).
      if (shown++ % 6 === 0) showState();
      if (flags & 2) {
        const n = ik.ik_downloads();
        for (let i = 0; i < n; i++) {
          ik.ik_download_name(i);
          const name = text();
          download(name, bytesAt(ik.ik_download_bytes(i), ik.ik_download_len(i)));
        }
        ik.ik_downloads_done();
      }
      if (flags & 4) {
        while (ik.ik_next_message()) say(text(), false);
      }
      if (!once && !manual) requestAnimationFrame((t) => frame(t, false));
    }
    if (location.hash.length > 1) openLink(location.hash.slice(1));
    if (!manual) requestAnimationFrame((t) => frame(t, false));
    canvas.focus();
  }
})();
