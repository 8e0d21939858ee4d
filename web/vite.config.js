// vite.config.js: the front end's build. Relative asset paths (the server
// serves web/dist at /), one bundle, no source maps in dist.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, sourcemap: false, chunkSizeWarningLimit: 1200 },
  server: { proxy: { '/api': process.env.STRIKELAB_URL || 'http://127.0.0.1:8080' } },
});
