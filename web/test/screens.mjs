// The page's screens, for browser.mjs: ?size=WxH (the app keeps its size, the canvas draws it
// at the size it is shown) and a high-density screen (devicePixelRatio 2).
import path from "node:path";

export async function screens({ browser, url, page, open, fitIn, check, errors, results, out, stamp }) {
  // 5c. ?size=WxH: the app keeps that size; the canvas draws it at the size it is shown.
  await open("size=800x600&manual");
  await page.evaluate(() => window.ikchain.frame(1000));
  results.size_param = await page.evaluate(() => {
    const c = document.getElementById("ikchain");
    const ik = window.ikchain.exports;
    const r = c.getBoundingClientRect();
    const shown = Math.min(r.width / 800, r.height / 600);
    return [ik.ik_width(), ik.ik_height(), c.width, c.height, Math.round(800 * Math.max(1, shown * devicePixelRatio))];
  });
  // The app keeps 800x600; the canvas draws it at the size it is shown (the stage is larger).
  const [sw, sh, sbw, sbh, swant] = results.size_param;
  check(sw === 800 && sh === 600 && sbw === swant && Math.abs(sbh - (sbw * 3) / 4) <= 1 && sbw > 800,
        `?size=800x600: the app ${sw}x${sh}, the canvas ${sbw}x${sbh} (expected ${swant} wide)`);
  // The pointer still lands in app pixels.
  {
    const b = await page.locator("#ikchain").boundingBox();
    const a = fitIn(b, 800, 600);
    await page.mouse.move(a.x + 610 * a.scale, a.y + 170 * a.scale);
    await page.evaluate(() => window.ikchain.frame(1100));
    const t = (await page.evaluate(() => window.ikchain.state())).target;
    check(Math.abs(t[0] - 610) < 1.5 && Math.abs(t[1] - 170) < 1.5, `?size=800x600 enlarged: the target at ${t}, not (610, 170)`);
  }

  stamp("5c2. devicePixelRatio 2");
  // 5c2. A high-density screen: frames are drawn at the shown size in device pixels, the app
  // keeps its coordinates, the pointer lands where it points, the HUD is scaled with the picture.
  {
    const hi = await browser.newContext({ viewport: { width: 1400, height: 860 }, deviceScaleFactor: 2 });
    const hp = await hi.newPage();
    hp.on("pageerror", (e) => errors.push(e.message));
    hp.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
    await hp.goto(url + (url.includes("?") ? "&" : "?") + "manual");
    await hp.waitForFunction(() => window.ikchain !== undefined && window.ikchain.exports !== undefined, null, { timeout: 20000 });
    const b = await hp.locator("#ikchain").boundingBox();
    const a = fitIn(b, 1280, 720);
    await hp.mouse.move(a.x + 880 * a.scale, a.y + 250 * a.scale);
    for (let k = 0; k < 30; k++) await hp.evaluate((k) => window.ikchain.frame(1000 + k * 16), k);
    const hs = await hp.evaluate(() => {
      const c = document.getElementById("ikchain");
      const s = window.ikchain.state();
      return { dpr: devicePixelRatio, backing: [c.width, c.height], size: s.size, target: s.target };
    });
    const want = Math.round(1280 * a.scale * 2);
    results.device_pixel_ratio_2 = { ...hs, shown: [Math.round(1280 * a.scale), Math.round(720 * a.scale)] };
    check(hs.dpr === 2 && hs.backing[0] === want && hs.size.join() === "1280,720",
          `devicePixelRatio 2: the canvas ${hs.backing} for ${want} device pixels wide, the app ${hs.size}`);
    check(Math.abs(hs.target[0] - 880) < 1 && Math.abs(hs.target[1] - 250) < 1,
          `devicePixelRatio 2: the target at ${hs.target}, not (880, 250)`);
    await hp.screenshot({ path: path.join(out, "page-dpr2.png") });
    await hi.close();
  }

}
