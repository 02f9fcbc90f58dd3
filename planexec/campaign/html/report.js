// report.html's only script: copy buttons and the trial table's kind filter.
// No network, no library: it must work from file:// on a machine with nothing else.
"use strict";

function copyText(text, button) {
  const done = (label) => {
    button.textContent = label;
    setTimeout(() => { button.textContent = "copy"; }, 1500);
  };
  const fallback = () => {
    // file:// is not a secure context everywhere: the old way, through a selection
    const area = document.createElement("textarea");
    area.value = text;
    area.setAttribute("readonly", "");
    area.style.position = "fixed";
    area.style.opacity = "0";
    document.body.appendChild(area);
    area.select();
    let ok = false;
    try { ok = document.execCommand("copy"); } catch (_err) { ok = false; }
    document.body.removeChild(area);
    done(ok ? "copied" : "select it and copy");
  };
  if (navigator.clipboard && window.isSecureContext) {
    navigator.clipboard.writeText(text).then(() => done("copied"), fallback);
  } else {
    fallback();
  }
}

document.addEventListener("click", (event) => {
  const button = event.target.closest("button.copy");
  if (!button) { return; }
  const source = document.getElementById(button.dataset.target);
  if (source) { copyText(source.textContent, button); }
});

document.addEventListener("change", (event) => {
  if (event.target.id !== "kind-filter") { return; }
  const kind = event.target.value;
  for (const row of document.querySelectorAll("#trials tbody tr")) {
    row.hidden = kind !== "" && row.dataset.kind !== kind;
  }
});
