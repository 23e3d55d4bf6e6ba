// Vite's `?worker&url` import: the module bundled as a worker script, its URL as the default export.
declare module '*?worker&url' {
  const url: string;
  export default url;
}
