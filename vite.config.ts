// Vite serves the repository root: index.html at the top, sources under web/, the WASM
// facade built into web/pkg/ by scripts/build-wasm.mjs.
//
// The same Content-Security-Policy is sent as a header by the dev and preview servers and
// stands as a <meta> in index.html (for any other static host); the build fails if the two
// drift apart. Only the page's own origin is allowed, plus 'wasm-unsafe-eval' to compile WASM.

import { readFileSync, statSync } from 'node:fs';
import { extname, join, resolve, sep } from 'node:path';
import { gzipSync } from 'node:zlib';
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

/** Content types of the built assets the preview server sends compressed. */
const COMPRESSED_TYPES: Record<string, string> = {
  '.js': 'text/javascript',
  '.css': 'text/css',
  '.wasm': 'application/wasm',
};

/**
 * `vite preview` serves the built app's hashed assets as a production static host does:
 * compressed once (gzip -9, kept in memory until the file changes) instead of on every request,
 * and cacheable for good, since a changed file gets a new name. Vite's own preview compresses
 * each response anew (the WASM module alone takes 20-25 ms of the server's one thread, which
 * delays every other file of a cold load), and sends `no-cache`, so the analysis worker fetched
 * the glue module the page had just fetched.
 */
function precompressedAssets(): Plugin {
  return {
    name: 'lipsurf-precompressed-assets',
    configurePreviewServer(server) {
      const assets = resolve(server.config.root, server.config.build.outDir, 'assets');
      const cache = new Map<string, { mtimeMs: number; gzip: Buffer }>();
      server.middlewares.use((req, res, next) => {
        const path = (req.url ?? '').split('?')[0]!;
        const type = COMPRESSED_TYPES[extname(path)];
        const accepts = /\bgzip\b/.test(String(req.headers['accept-encoding'] ?? ''));
        if (!path.startsWith('/assets/') || !type || !accepts || (req.method !== 'GET' && req.method !== 'HEAD')) {
          return next();
        }
        let file: string;
        let mtimeMs: number;
        try {
          file = join(assets, decodeURIComponent(path.slice('/assets/'.length)));
          if (!file.startsWith(assets + sep)) return next();
          mtimeMs = statSync(file).mtimeMs;
        } catch {
          return next(); // a malformed name or no such file: Vite answers as before
        }
        let hit = cache.get(file);
        if (hit?.mtimeMs !== mtimeMs) {
          hit = { mtimeMs, gzip: gzipSync(readFileSync(file), { level: 9 }) };
          cache.set(file, hit);
        }
        for (const [name, value] of Object.entries(SECURITY_HEADERS)) res.setHeader(name, value);
        res.setHeader('Content-Type', type);
        res.setHeader('Content-Encoding', 'gzip');
        res.setHeader('Content-Length', hit.gzip.length);
        res.setHeader('Vary', 'Accept-Encoding');
        res.setHeader('Cache-Control', 'public, max-age=31536000, immutable');
        res.end(req.method === 'HEAD' ? undefined : hit.gzip);
      });
    },
  };
}

export default defineConfig({
  root: '.',
  publicDir: false,
  plugins: [cspMetaMatches(), minifyLiteGlue(), precompressedAssets()],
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
