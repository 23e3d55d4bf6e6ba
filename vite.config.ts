// Vite serves the repository root: index.html at the top, sources under web/, the WASM
// facade built into web/pkg/ by scripts/build-wasm.mjs.
//
// The same Content-Security-Policy is sent as a header by the dev and preview servers and
// stands as a <meta> in index.html (for any other static host); the build fails if the two
// drift apart. Only the page's own origin is allowed, plus 'wasm-unsafe-eval' to compile WASM.

import { minifySync } from 'rolldown/utils';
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

/** The emitted glue asset's file name (hashed). */
const LITE_GLUE = /lipsurf_wasm_lite-[\w-]+\.js$/;

/**
 * Minifies the first-load module's wasm-bindgen glue, which the page and the analysis worker
 * import by URL (`importLiteGlue` in web/ui/lipsurf.ts) and Vite therefore emits as an asset, as it is.
 * The page's build holds the worker's assets too, so it runs there only.
 */
function minifyLiteGlue(): Plugin {
  return {
    name: 'lipsurf-minify-lite-glue',
    apply: 'build',
    generateBundle(_options, bundle) {
      for (const file of Object.values(bundle)) {
        if (file.type !== 'asset' || !LITE_GLUE.test(file.fileName)) continue;
        const source = typeof file.source === 'string' ? file.source : new TextDecoder().decode(file.source);
        const out = minifySync(file.fileName, source, { compress: true, mangle: true });
        if (out.errors.length > 0) throw new Error(`minifying ${file.fileName}: ${out.errors[0]!.message}`);
        file.source = out.code;
      }
    },
    // The Animate page fetches it at once, beside its WASM, rather than when its script runs.
    transformIndexHtml: {
      order: 'post',
      handler(html, ctx) {
        const glue = Object.keys(ctx.bundle ?? {}).find((name) => LITE_GLUE.test(name));
        if (!glue || !ctx.path.endsWith('/index.html')) return html;
        return html.replace('</head>', `  <link rel="modulepreload" crossorigin href="/${glue}">\n  </head>`);
      },
    },
  };
}

export default defineConfig({
  root: '.',
  publicDir: false,
  plugins: [cspMetaMatches(), minifyLiteGlue()],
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
