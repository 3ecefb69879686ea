// node shot.js URL OUT.png WAIT_S: the page in headless Chromium (software WebGL for the 3D panel),
// WAIT_S seconds to load the flight, the 3D panel's first-run tooltip dismissed, one screenshot.
const puppeteer = require("puppeteer-core");

(async () => {
  const [url, out, waitS] = [process.argv[2], process.argv[3], Number(process.argv[4] || 40)];
  const browser = await puppeteer.launch({
    executablePath: "/usr/bin/chromium", headless: "new", protocolTimeout: 600000,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1600,900"],
    defaultViewport: { width: 1600, height: 900 },
  });
  const page = await browser.newPage();
  page.on("pageerror", (e) => console.log("page error:", String(e).slice(0, 300)));
  await page.goto(url, { waitUntil: "load", timeout: 300000 });
  await new Promise((r) => setTimeout(r, waitS * 1000));
  await page.evaluate(() => {
    for (const el of document.querySelectorAll("div")) {
      if (el.childElementCount < 4 && /^Open settings to configure/.test(el.textContent || "")) {
        const button = el.parentElement && el.parentElement.querySelector("button");
        if (button) button.click();
      }
    }
  });
  await new Promise((r) => setTimeout(r, 2000));
  await page.screenshot({ path: out });
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
