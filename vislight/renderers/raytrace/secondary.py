"""Secondary rays: mirror reflection, refraction by Snell's law and straight-through
transparency, spawned from the hits (docs/model.md, "Global terms")."""

from __future__ import annotations

import numpy as np

from vislight.rays.optics import _norm, offset_origins, schlick
from vislight.renderers.raytrace import options
from vislight.renderers.raytrace.options import _kernels, _numpy_form


class SecondaryRays:
    """Reflected, refracted and transmitted rays (a part of :class:`Tracer`)."""

    def _spawn(self, mesh, p, d, n, ng, pix, w, layers, depth, alpha=None) -> list[tuple]:
        """Reflected, refracted and pass-through rays; ``alpha``: the opacity per hit
        where it varies (else the mesh's).

        docs/model.md, "Reflection and transmission".
        """
        mat = mesh.material
        a = mesh.opacity if alpha is None else alpha
        out: list[tuple] = []
        eps = self.geometry.eps
        thr = self.min_weight
        if np.any(a < 1.0):
            # Straight through a translucent surface (VTK-style opacity blending).
            wt = (1.0 - a) * w
            keep = (wt > thr) & (layers < options.MAX_LAYERS)
            if np.any(keep):
                dk, ngk = d[keep], ng[keep]
                orig, _ = offset_origins(p[keep], dk, ngk, np.einsum("ij,ij->i", dk, ngk), eps)
                out.append((orig, dk, pix[keep], wt[keep], layers[keep] + 1, "transparency"))
        if not mat.is_global or depth >= self.max_depth:
            return out
        if mat.transmission == 0 and not _numpy_form():  # a mirror: one compiled pass
            refl_w = a * w * mat.reflectivity
            keep = refl_w > thr
            pos = np.cumsum(keep, dtype=np.int64)
            m = int(pos[-1]) if pos.size else 0
            if m:
                pos -= 1
                orig, r = np.empty((m, 3)), np.empty((m, 3))
                kern = _kernels()
                fn = kern.reflect_rays if self._parallel is None else kern.reflect_rays_serial
                f64 = [np.ascontiguousarray(x, dtype=np.float64) for x in (p, d, n, ng)]
                fn(*f64, keep, pos, eps, orig, r)
                out.append((orig, r, pix[keep], refl_w[keep], layers[keep], "reflection"))
            return out
        nlen = _norm(n)[:, None]
        n = np.divide(n, nlen, out=ng.copy(), where=nlen > 1e-12)
        dn = np.einsum("ij,ij->i", d, n)
        nf = np.where((dn < 0)[:, None], n, -n)  # shading normal facing the incoming ray
        cos_i = np.abs(dn)
        kr = np.full(p.shape[0], mat.reflectivity)
        refl_w = a * w * kr
        if mat.transmission > 0:
            entering = np.einsum("ij,ij->i", d, ng) < 0
            eta = np.where(entering, 1.0 / mat.ior, mat.ior)
            k = 1.0 - eta**2 * (1.0 - cos_i**2)
            tir = k < 0
            cos_t = np.sqrt(np.maximum(k, 0.0))
            t_dir = eta[:, None] * d + (eta * cos_i - cos_t)[:, None] * nf  # Snell's law
            F = schlick(
                cos_i, cos_t, np.where(entering, 1.0, mat.ior), np.where(entering, mat.ior, 1.0)
            )
            F[tir] = 1.0  # total internal reflection
            refl_w = refl_w + a * w * mat.transmission * F
            wt = a * w * mat.transmission * (1.0 - F)
            keep = wt > thr
            if np.any(keep):
                td = t_dir[keep]
                td /= _norm(td)[:, None]
                ngk = ng[keep]
                cos = np.einsum("ij,ij->i", td, ngk)
                cos[cos == 0] = -1e-12  # grazing: go through
                orig, _ = offset_origins(p[keep], td, ngk, cos, eps)
                out.append((orig, td, pix[keep], wt[keep], layers[keep], "refraction"))
        keep = refl_w > thr
        if np.any(keep):
            dk, nk, ngk = d[keep], nf[keep], ng[keep]
            r = dk - 2.0 * np.einsum("ij,ij->i", dk, nk)[:, None] * nk  # d - 2 (d.n) n
            # A shading normal can send r below the surface: reflect about the face then.
            incoming_side = -np.sign(np.einsum("ij,ij->i", dk, ngk))
            bad = np.sign(np.einsum("ij,ij->i", r, ngk)) != incoming_side
            if np.any(bad):
                gb = ngk[bad]
                r[bad] = dk[bad] - 2.0 * np.einsum("ij,ij->i", dk[bad], gb)[:, None] * gb
            r /= _norm(r)[:, None]
            cos = np.einsum("ij,ij->i", r, ngk)
            cos = np.where(cos == 0, 1e-12 * np.where(incoming_side == 0, 1.0, incoming_side), cos)
            orig, _ = offset_origins(p[keep], r, ngk, cos, eps)
            out.append((orig, r, pix[keep], refl_w[keep], layers[keep], "reflection"))
        return out
