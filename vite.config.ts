// Vite serves the repository root: index.html at the top, sources under web/, the WASM
// facade built into web/pkg/ by scripts/build-wasm.mjs.
//
// The same Content-Security-Policy is sent as a header by the dev and preview servers and
// stands as a <meta> in index.html (for any other static host); the build fails if the two
// drift apart. Only the page's own origin is allowed, plus 'wasm-unsafe-eval' to compile WASM.

import { defineConfig, type Plugin } from 'vite';

const CSP_DIRECTIVES = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self'",
  "style-src 'self'",
  'img-src \'self\' data: blob:',
  "media-src 'self' blob:",
  "connect-src 'self'",
  "font-src 'self'",
  "object-src 'none'",
  "base-uri 'self'",
  "form-action 'self'",
];

/** The policy in index.html's <meta> (frame-ancestors is ignored there, so it is header-only). */
export const CSP_META = CSP_DIRECTIVES.join('; ');
export const CSP_HEADER = [...CSP_DIRECTIVES, "frame-ancestors 'none'"].join('; ');

const SECURITY_HEADERS = {
  'Content-Security-Policy': CSP_HEADER,
  'X-Content-Type-Options': 'nosniff',
  'Referrer-Policy': 'no-referrer',
  'Cross-Origin-Opener-Policy': 'same-origin',
};

/** Fails dev and build when index.html's CSP <meta> is not exactly CSP_META. */
function cspMetaMatches(): Plugin {
  return {
    name: 'lipsurf-csp-meta',
    transformIndexHtml(html) {
      const meta = /<meta\s+http-equiv="Content-Security-Policy"\s+content="([^"]*)"/.exec(html);
      if (!meta || meta[1] !== CSP_META) {
        throw new Error(`index.html's Content-Security-Policy <meta> must read:\n  ${CSP_META}`);
      }
      return html;
    },
  };
}

export default defineConfig({
  root: '.',
  publicDir: false,
  plugins: [cspMetaMatches()],
  server: {
    host: '127.0.0.1',
    port: 5173,
    strictPort: true,
    headers: SECURITY_HEADERS,
    watch: {
      // Cargo's output and the Rust sources are not the web app's inputs.
      ignored: ['**/target/**', '**/target-*/**', '**/core/**', '**/tests/**', '**/dist/**'],
    },
  },
  preview: {
    host: '127.0.0.1',
    port: 4173,
    strictPort: true,
    headers: SECURITY_HEADERS,
  },
  worker: { format: 'es' },
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    // Never turn an asset into a data: URL: the WASM must be fetched from the origin.
    assetsInlineLimit: 0,
    // The three pages: Animate (index.html), Train and Live.
    rollupOptions: {
      input: { index: 'index.html', train: 'train.html', live: 'live.html' },
    },
  },
});
