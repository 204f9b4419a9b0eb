"""Figures: coverage maps over terrain (matplotlib, Agg backend)."""
from __future__ import annotations

import numpy as np


def pyplot():
    """matplotlib.pyplot, on the Agg backend unless an inline backend is active
    (so figures render without a display)."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def hillshade(elevation: np.ndarray, cell_size_m: float, azimuth_deg=315.0, altitude_deg=45.0):
    """Lambertian hillshade in [0, 1] of an elevation grid (row 0 north)."""
    dz_dy, dz_dx = np.gradient(elevation.astype(np.float64), cell_size_m)
    # Rows run south, so north-facing slopes have dz/dy > 0 in grid terms.
    slope = np.arctan(np.hypot(dz_dx, dz_dy))
    aspect = np.arctan2(-dz_dx, dz_dy)
    az = np.radians(azimuth_deg)
    alt = np.radians(altitude_deg)
    shade = np.sin(alt) * np.cos(slope) + np.cos(alt) * np.sin(slope) * np.cos(az - aspect)
    return np.clip(shade, 0.0, 1.0)


def plot_coverage(ax, terrain, map_dbm, uav_xyz=None, bs_xy=None, users_xy=None,
                  vmin=None, vmax=None, alpha=0.75, title=None):
    """Draw a coverage map (dBm) over the terrain's hillshade on ``ax``.

    Markers: UAVs as triangles, the BS as a square, users as dots; all in the
    grid frame (metres, y growing southwards as rows do). Returns the image
    handle of the coverage layer, for a colour bar.
    """
    size_km = terrain.size_m / 1000.0
    extent = (0.0, size_km, size_km, 0.0)  # row 0 at the top
    ax.imshow(hillshade(np.asarray(terrain.elevation), terrain.cell_size_m), cmap="gray",
              extent=extent, interpolation="bilinear")
    forest = np.asarray(terrain.forest)
    if forest.any():
        ax.contour(np.linspace(0, size_km, forest.shape[1]),
                   np.linspace(0, size_km, forest.shape[0]), forest.astype(float),
                   levels=[0.5], colors="darkgreen", linewidths=0.6)
    image = ax.imshow(map_dbm, cmap="viridis", alpha=alpha, extent=extent, vmin=vmin, vmax=vmax,
                      interpolation="nearest")
    if uav_xyz is not None:
        uavs = np.atleast_2d(np.asarray(uav_xyz, dtype=float))
        ax.scatter(uavs[:, 0] / 1000, uavs[:, 1] / 1000, marker="^", s=90, c="red",
                   edgecolors="white", label="UAV", zorder=5)
    if bs_xy is not None:
        bs = np.atleast_2d(np.asarray(bs_xy, dtype=float))
        ax.scatter(bs[:, 0] / 1000, bs[:, 1] / 1000, marker="s", s=80, c="magenta",
                   edgecolors="white", label="BS", zorder=5)
    if users_xy is not None:
        users = np.atleast_2d(np.asarray(users_xy, dtype=float))
        ax.scatter(users[:, 0] / 1000, users[:, 1] / 1000, marker="o", s=18, c="white",
                   edgecolors="black", label="users", zorder=5)
    ax.set_xlabel("x (km, east)")
    ax.set_ylabel("y (km, south)")
    ax.set_xlim(0, size_km)
    ax.set_ylim(size_km, 0)
    if title:
        ax.set_title(title)
    if uav_xyz is not None or bs_xy is not None or users_xy is not None:
        ax.legend(loc="upper right", fontsize=8)
    return image


def save_coverage_png(path, terrain, map_dbm, uav_xyz=None, bs_xy=None, users_xy=None,
                      title=None, dpi=120):
    """Write a PNG of the coverage map over terrain with markers and a colour bar."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    try:
        image = plot_coverage(ax, terrain, map_dbm, uav_xyz=uav_xyz, bs_xy=bs_xy,
                              users_xy=users_xy, title=title)
        bar = fig.colorbar(image, ax=ax)
        bar.set_label("received power (dBm)")
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)


def render_env_rgb(env, width_px=640, height_px=560):
    """An RGB array (H, W, 3) of the environment's current state: coverage map
    over terrain, BS, users, UAVs, the UAV-user links (coloured by received
    power) and the dashed backhaul links to the BS."""
    plt = pyplot()
    info = env._last_info
    scenario = info["scenario"]
    uavs = np.asarray(scenario["uavs"], dtype=float)
    users = np.asarray(scenario["users"], dtype=float)
    bs = np.asarray(scenario["bs"], dtype=float)
    powers = np.asarray(info["user_power_dbm"], dtype=float)
    servers = np.asarray(info["user_server"], dtype=int)
    dpi = 100
    fig, ax = plt.subplots(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    try:
        image = plot_coverage(ax, env.terrain, env.coverage_map_dbm, uav_xyz=uavs,
                              bs_xy=bs[:2], users_xy=users[:, :2],
                              title=f"step {info['step']}, reward {info['reward']['total']:.3f}")
        cmap = plt.get_cmap("plasma")
        lo, hi = (powers.min(), powers.max()) if len(powers) else (0.0, 1.0)
        for (x, y, _), p, s in zip(users, powers, servers):
            t = 0.5 if hi <= lo else (p - lo) / (hi - lo)
            ax.plot([uavs[s, 0] / 1000, x / 1000], [uavs[s, 1] / 1000, y / 1000],
                    color=cmap(t), linewidth=0.8, zorder=4)
        for u in uavs:
            ax.plot([u[0] / 1000, bs[0] / 1000], [u[1] / 1000, bs[1] / 1000], "--",
                    color="magenta", linewidth=0.8, zorder=4)
        fig.colorbar(image, ax=ax).set_label("received power (dBm)")
        fig.tight_layout()
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        return rgba[:, :, :3].copy()
    finally:
        plt.close(fig)
