// End-to-end tests and browser benches in Debian's headless Chromium (no Playwright browser
// download). The app is served by `vite preview` from dist/, built by `vite build` first
// (scripts/test.mjs and scripts/bench.mjs do that).
//
//   LIPSURF_CHROMIUM   browser binary (default /usr/bin/chromium)
//   LIPSURF_E2E_PORT   port of the preview server (default 4317)

import { defineConfig } from '@playwright/test';

const chromium = process.env['LIPSURF_CHROMIUM'] || '/usr/bin/chromium';
const port = Number(process.env['LIPSURF_E2E_PORT'] || 4317);

export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--autoplay-policy=no-user-gesture-required',
];

export default defineConfig({
  forbidOnly: Boolean(process.env['CI']),
  retries: 0,
  workers: 1,
  reporter: [['list']],
  timeout: 30_000,
  outputDir: 'test-results',
  use: {
    baseURL: `http://127.0.0.1:${port}`,
    headless: true,
    launchOptions: { executablePath: chromium, args: CHROMIUM_ARGS },
    trace: 'off',
    screenshot: 'only-on-failure',
  },
  projects: [
    { name: 'e2e', testDir: 'tests/e2e', testMatch: '**/*.spec.ts' },
    { name: 'bench', testDir: 'tests/bench', testMatch: '**/*.bench.ts', timeout: 180_000 },
  ],
  webServer: {
    // --bypass-lock: a run started right after another finds the last server's lock while
    // that process is still exiting, and Vite would refuse to start; --strictPort still
    // refuses a port that is really taken.
    command: `node node_modules/vite/bin/vite.js preview --host 127.0.0.1 --port ${port} --strictPort --bypass-lock`,
    url: `http://127.0.0.1:${port}/`,
    reuseExistingServer: false,
    timeout: 30_000,
    stdout: 'ignore',
    stderr: 'pipe',
  },
});
