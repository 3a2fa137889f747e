// Vite builds the console into ENGRAM_WEB_OUT (CMake passes
// ${CMAKE_BINARY_DIR}/web/dist; engramd serves it) or web/dist. Everything is
// bundled: no CDN, the console works on a closed network.
import { defineConfig } from 'vite';

export default defineConfig({
  root: '.',
  base: '/',
  build: {
    outDir: process.env.ENGRAM_WEB_OUT || 'dist',
    emptyOutDir: true,
    // three.js is most of the bundle; one file is what engramd serves best.
    chunkSizeWarningLimit: 1000,
    sourcemap: false,
  },
  server: {
    // `npm run dev` against a running engramd (docs/web.md).
    proxy: { '/v1': process.env.ENGRAM_URL || 'http://127.0.0.1:8080' },
  },
});
