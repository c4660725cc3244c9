"""The HTML convergence report: built only from the JSON and EXR files that `vpt validate`,
`vpt converge`, `vpt calibrate`, `vpt chi2` and `vpt mutants` wrote into one folder, so every
figure on a page names the file it came from. Self-contained pages: images are PNG data URIs,
plots inline SVG, and a Content-Security-Policy forbids any request leaving the page."""
