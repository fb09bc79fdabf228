"""The results contract: every HDF5 dataset the tool writes, declared once.

The writers use it (:func:`pipeline.h5io.put` refuses a dataset of a result file that is not
declared here, or declared with other units, and writes its description and the file's schema
version), the readers use it (units checked, names of older schema versions mapped:
:func:`pipeline.h5io.dataset`), and ``docs/results.md`` is generated from it::

    python -m pipeline.schema > docs/results.md

(a test checks that the file is up to date).

Adding a dataset is one :class:`Dataset` entry in the file's :class:`ResultFile` below, e.g.::

    Dataset("soil_force/footprint_along_track_m", "m", "scalar or [n_points]",
            "extent of each load's footprint along the track (x); 0: a point load", since=2),

A path may hold placeholders in braces, each matching one path segment: ``{scenario}``,
``{car}``, ... (``{case_key}`` matches a dotted case key, e.g. ``simulation.speed_m_per_s``).
Units are the exact ``units`` attribute (``"1"`` dimensionless, ``""`` labels); :data:`ANY`
means "the unit of the quantity named by the path" (swept case keys).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from functools import cache

__all__ = [
    "SCHEMA_VERSION",
    "ANY",
    "Dataset",
    "ResultFile",
    "FILES",
    "SchemaError",
    "file_names",
    "lookup",
    "old_path",
    "declared",
    "markdown",
    "columns",
]

#: Version of the contract the writers follow (file attribute ``schema_version``). 2: the
#: MTVV is ``mtvv_m_per_s`` (schema 1: ``weighted_rms_m_per_s``); schema versions are written
#: in sweep.h5 and optimize.h5 too (a file without the attribute is schema 1).
SCHEMA_VERSION = 2

#: Units "of the quantity the path names" (checked to be present, not compared).
ANY = "*"


class SchemaError(ValueError):
    """A writer tried to write a dataset the results contract does not declare (as written)."""


@dataclass(frozen=True)
class Dataset:
    """One dataset of a result file.

    Attributes
    ----------
    path : str
        Path in the file (placeholders in braces match one segment).
    units : str
        The ``units`` attribute (``"1"`` dimensionless, ``""`` labels; :data:`ANY`: the unit of
        the quantity the path names).
    shape : str
        Shape in words, e.g. ``"[n_t, n_points]"``, ``"scalar"``.
    description : str
        What it is (written as the dataset's ``description`` attribute).
    dtype : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"`` (UTF-8 strings) or ``"any"``.
    since : int
        Schema version that introduced it (under this name).
    renamed_from : str or None
        Its path in files of older schema versions (read through :func:`lookup`).
    """

    path: str
    units: str
    shape: str
    description: str
    dtype: str = "float"
    since: int = 1
    renamed_from: str | None = None


@dataclass(frozen=True)
class ResultFile:
    """One result file (or one variant of it, when case kinds write different content).

    Attributes
    ----------
    name : str
        File name as written (e.g. ``"vehicle_track.h5"``); identifies the file's schema.
    title : str
        Heading in ``docs/results.md``.
    datasets : tuple of Dataset
    intro, notes : str
        Markdown paragraphs before and after the table.
    """

    name: str
    title: str
    datasets: tuple[Dataset, ...]
    intro: str = ""
    notes: str = ""


D = Dataset

_FORCES = (
    D("time_s", "s", "[n_t]", "sampling times (uniform)"),
    D("soil_force/force_n", "N", "[n_t, n_points]",
      "force of the track on the soil, positive downward (static weights included)"),
    D("soil_force/x_m", "m", "[n_points]", "force point positions along the track"),
    D("soil_force/y_m", "m", "[n_points]", "force point positions across the track"),
    D("soil_force/footprint_along_track_m", "m", "scalar or [n_points]",
      "extent along the track (x) of the rectangle each force is spread over uniformly, "
      "centred at (x_m, y_m); 0: a point load (optional in a user's forces file: absent = 0)",
      since=2),
    D("soil_force/footprint_across_track_m", "m", "scalar or [n_points]",
      "extent across the track (y) of that rectangle; 0: a point load (both extents > 0 or "
      "both 0 at every point)", since=2),
)

VEHICLE_TRACK = ResultFile(
    "vehicle_track.h5", "`scenarios/<scenario>/vehicle_track.h5` (step one)",
    (
        _FORCES[0],
        D("contact/force_n", "N", "[n_t, n_wheels]",
          "wheel/rail contact force, compression positive (one rail)"),
        D("contact/wheel_label", "", "[n_wheels]", "wheel names", "str"),
        D("contact/wheel_x0_m", "m", "[n_wheels]",
          "wheel position along the track at time_s[0]"),
        D("contact/speed_m_per_s", "m/s", "scalar",
          "vehicle speed (wheel position = x0 + speed (t - t0))"),
        D("contact/static_wheel_load_n", "N", "[n_wheels]",
          "wheel loads in the coupled static equilibrium at the start (one rail)"),
        D("contact/peak_force_n", "N", "[n_wheels]",
          "largest contact force over every time step (not only the output samples)"),
        D("contact/min_force_n", "N", "[n_wheels]",
          "smallest contact force over every time step (0: loss of contact)"),
        D("contact/compression_m", "m", "[n_t, n_wheels]",
          "Hertz contact compression (negative: loss of contact)"),
        *_FORCES[1:],
        D("soil_force/track_weight_n", "N", "[n_points]",
          "constant part of soil_force/force_n due to the track's own weight"),
        D("vehicle/displacement", "m or rad", "[n_t, n_dof]",
          "vehicle DOFs from the unloaded geometry, z up (unit per DOF in vehicle/dof_unit)"),
        D("vehicle/dof_label", "", "[n_dof]", "DOF names", "str"),
        D("vehicle/dof_unit", "", "[n_dof]", "`m` (bounce) or `rad` (pitch)", "str"),
        D("rail/deflection_at_wheel_m", "m", "[n_t, n_wheels]",
          "rail deflection under each wheel, up positive"),
    ),
    intro="Step one models one rail (a symmetric half vehicle on a half track): its "
          "per-sleeper soil force is written at both rails (two points per sleeper: every "
          "sleeper at -y, then every sleeper at +y), each spread over its footprint on the "
          "soil surface as the `[bearing]` model gives it (default: the sleeper's bearing "
          "area spread through the ballast, two halves at y = +-0.725 m; "
          "`docs/theory/soil.md`), so the `soil_force/` points stand for the whole track.",
    notes="File attributes: `case`, `scenario`, `schema_version`.\n\n"
          "A user can drive step two with forces of their own: a file with `time_s` and the "
          "three `soil_force/` datasets `force_n`, `x_m`, `y_m` (units as above) named by "
          "`[soil] forces_file = \"forces.h5\"` (relative to the case folder), and optionally "
          "the two `soil_force/footprint_*` datasets (absent: point loads). The other "
          "datasets are not needed.",
)

_GROUND = (
    D("ground/time_s", "s", "[n_t]", "sampling times (uniform)"),
    D("ground/velocity_m_per_s", "m/s", "[n_t, n_receivers]",
      "vertical surface velocity, positive upward"),
    D("ground/receiver_xy_m", "m", "[n_receivers, 2]", "receiver positions (x, y)"),
    D("ground/receiver_distance_m", "m", "[n_receivers]",
      "distance of each receiver from the track axis, abs(y)"),
)

SOIL = ResultFile(
    "soil.h5", "`scenarios/<scenario>/soil.h5` (step two; `soil.h5` of the Lamb case)", _GROUND,
    notes="Attributes of `ground/`: `transfer_function_key` (the cache key of the soil's "
          "transfer functions; `direct-3d` on the 3D route), `fmax_hz` (frequency actually "
          "resolved). File attributes: `case`, `scenario`, `schema_version`. The Lamb case "
          "writes the same layout (the FE velocity of its point source).",
)

#: ``comparison/<scenario>/`` of post.h5: a measurement beside the prediction.
_COMPARED = (
    ("mtvv_m_per_s", "m/s", "MTVV (ISO 2631-2 W_m, max 1 s running RMS)"),
    ("ppv_m_per_s", "m/s", "PPV"),
    ("vdb", "dB re 1e-6 in/s", "FTA max 1 s level"),
    ("kb_fmax_m_per_s", "m/s", "DIN 4150-2 KB_Fmax"),
    ("scalogram_peak_m_per_s", "m/s", "scalogram maximum"),
    ("scalogram_peak_frequency_hz", "Hz", "frequency of the scalogram maximum"),
)
_C = "comparison/{scenario}/"
_COMPARISON = (
    D(_C + "time_s", "s", "[n_t]", "common times of the measured and predicted records",
      since=2),
    D(_C + "time_shift_s", "s", "scalar",
      "measured time of an event minus its predicted time (removed)", since=2),
    D(_C + "correlation", "1", "scalar",
      "normalized cross-correlation at the shift (NaN: alignment not by cross-correlation)",
      since=2),
    D(_C + "receiver_label", "", "[n_measured]", "the measurement's receiver names", "str",
      since=2),
    D(_C + "receiver_xy_m", "m", "[n_measured, 2]", "measured receiver positions", since=2),
    D(_C + "receiver_distance_m", "m", "[n_measured]", "their distances from the track axis",
      since=2),
    D(_C + "predicted_receiver_index", "1", "[n_measured]",
      "column of scenarios/<name>/velocity_m_per_s matched by position", "int", since=2),
    *(D(_C + side + "/" + name, u, "[n_measured]", words + f" ({side})", since=2)
      for side in ("measured", "predicted") for name, u, words in _COMPARED),
    *(D(_C + side + "/velocity_m_per_s", "m/s", "[n_t, n_measured]",
        f"vertical velocity ({side}), after the documented processing", since=2)
      for side in ("measured", "predicted")),
    *(D(_C + side + "/wm_running_rms_m_per_s", "m/s", "[n_t, n_measured]",
        f"1 s linear running RMS of the ISO 2631-2 W_m-weighted velocity ({side})", since=2)
      for side in ("measured", "predicted")),
    *(D(_C + side + "/third_octave_db", "dB re 1e-9 m/s", "[n_measured, n_bands]",
        f"one-third-octave levels ({side})", since=2) for side in ("measured", "predicted")),
    *(D(_C + "predicted_over_measured/" + name, "1", "[n_measured]",
        words + ": predicted over measured (NaN: the measured value is zero)", since=2)
      for name, _, words in _COMPARED),
    *(D(_C + "difference_db/" + name, "dB", "[n_measured]",
        words + ": predicted minus measured, 20 log10 of the amplitude ratio", since=2)
      for name, u, words in _COMPARED if u != "Hz"),
    D(_C + "predicted_over_measured/third_octave", "1", "[n_measured, n_bands]",
      "one-third-octave amplitude ratio (NaN: an empty band)", since=2),
    D(_C + "difference_db/third_octave", "dB", "[n_measured, n_bands]",
      "one-third-octave level difference (NaN: an empty band)", since=2),
)

POST_TRAM = ResultFile(
    "post.h5", "`post.h5` (step `post`, tram cases)",
    (
        D("receiver_distance_m", "m", "[n_receivers]", "receiver distances from the track axis"),
        D("third_octave_centre_hz", "Hz", "[n_bands]", "exact IEC 61260-1 base-10 band centres"),
        D("third_octave_label", "", "[n_bands]", "nominal band labels", "str"),
        D("scenarios/{scenario}/time_s", "s", "[n_t]", "sampling times"),
        D("scenarios/{scenario}/velocity_m_per_s", "m/s", "[n_t, n_receivers]",
          "vertical ground velocity, positive upward"),
        D("scenarios/{scenario}/mtvv_m_per_s", "m/s", "[n_receivers]",
          "MTVV: maximum 1 s running RMS of the ISO 2631-2 W_m-weighted vertical velocity",
          since=2, renamed_from="scenarios/{scenario}/weighted_rms_m_per_s"),
        D("scenarios/{scenario}/ppv_m_per_s", "m/s", "[n_receivers]",
          "peak particle velocity (vertical)"),
        D("scenarios/{scenario}/vdb", "dB re 1e-6 in/s", "[n_receivers]",
          "FTA (2018) maximum 1 s RMS velocity level"),
        D("scenarios/{scenario}/third_octave_db", "dB re 1e-9 m/s", "[n_receivers, n_bands]",
          "one-third-octave velocity levels (energy of the whole record)"),
        D("scenarios/{scenario}/reduction_ratio", "1", "[n_receivers]",
          "MTVV over the baseline's (NaN without a baseline scenario: attribute `nan_means`)"),
        D("scenarios/{scenario}/ppv_ratio", "1", "[n_receivers]",
          "PPV over the baseline's (written when the run has a baseline)"),
        D("scenarios/{scenario}/peak_contact_force_n", "N", "scalar",
          "largest wheel/rail contact force (written when step one ran)"),
        D("scenarios/{scenario}/kb_fmax_m_per_s", "m/s", "[n_receivers]",
          "DIN 4150-2 KB_Fmax (x 1e3 for the standard's mm/s)", since=2),
        D("scenarios/{scenario}/left_out_force_share", "1", "[n_receivers]",
          "share of the force variation beyond the soil model's radius, missing from each "
          "receiver", since=2),
        D("impacts/wheel_label", "", "[n_impacts]",
          "wheels in the order they reach the defect (the reference scenario, group attribute "
          "`scenario`: the baseline when the run has one; written when step one ran)", "str",
          since=2),
        D("impacts/defect_time_s", "s", "[n_impacts]", "time the wheel reaches the defect",
          since=2),
        D("impacts/window_s", "s", "[n_impacts, 2]",
          "window of the scalogram maximum (0.02 s before to 0.15 s after the defect)",
          since=2),
        D("impacts/contact_frequency_hz", "Hz", "[n_impacts]",
          "frequency of the complex Morlet scalogram maximum of that wheel's contact force "
          "(less its median) in the window", since=2),
        D("impacts/contact_amplitude_n", "N", "[n_impacts]", "that maximum", since=2),
        D("impacts/velocity_frequency_hz", "Hz", "[n_impacts]",
          "frequency of the scalogram maximum of the ground velocity at the receiver nearest "
          "2 m (group attribute `receiver_distance_m`) in the window", since=2),
        D("impacts/velocity_amplitude_m_per_s", "m/s", "[n_impacts]", "that maximum",
          since=2),
        *_COMPARISON,
        D("assessment/scenario", "", "[n_scenarios]", "scenario names (rows)", "str", since=2),
        D("assessment/value", ANY, "[n_scenarios, n_receivers]",
          "the criterion's indicator (group attribute `indicator`): m/s, or dB re 1e-6 in/s "
          "for VdB", since=2),
        D("assessment/verdict", "", "[n_scenarios, n_receivers]",
          "pass, fail or open (not decidable with the given inputs)", "str", since=2),
        D("assessment/limit_label", "", "[n_limits]", "names of the criterion's limits",
          "str", since=2),
        D("assessment/limit", ANY, "[n_limits]", "the limits, in the indicator's unit",
          since=2),
        D("assessment/kb_ftr_m_per_s", "m/s", "[n_scenarios, n_receivers]",
          "DIN 4150-2 KB_FTr (NaN: not needed, KB_Fmax <= A_u or > A_o, or no passages given; "
          "attribute `nan_means`)", since=2),
    ),
    notes="Attribute `description` of each `scenarios/<name>/` group: the scenario's "
          "description. File attributes: `case`, `schema_version`.",
)

POST_AXLE = ResultFile(
    "post.h5", "`post.h5` (axle-DVA cases)",
    (
        D("psd/frequency_hz", "Hz", "[n_f]", "frequency grid"),
        D("psd/dof_label", "", "[n_dof]",
          "`car_body_bounce`, `car_body_pitch`, `bogie1_bounce`, `bogie1_pitch`, "
          "`bogie2_bounce`, `bogie2_pitch`, `wheel1`..`wheel4`, then `dva1`..`dva4`", "str"),
        D("psd/{variant}/acceleration_psd", "(m/s^2)^2/Hz", "[n_f, n_dof]",
          "acceleration PSD ((rad/s^2)^2/Hz for pitch DOFs) of the variant `baseline`, `dva` "
          "or `dva_as_printed`; NaN in the dva columns of a variant without absorbers"),
        D("psd/{variant}/band_rms", "m/s^2", "[n_dof]",
          "RMS over the case's band (attribute `band_hz`; rad/s^2 for pitch)"),
        D("psd/{variant}/natural_frequency_hz", "Hz", "[n_dof]",
          "undamped natural frequencies of the variant's model"),
        D("psd/{variant}/dva_stiffness_n_per_m", "N/m", "scalar", "absorber stiffness"),
        D("psd/{variant}/dva_damping_n_s_per_m", "N s/m", "scalar", "absorber damping"),
        D("psd/{variant}/dva_mass_kg", "kg", "scalar", "absorber mass"),
        D("mass_ratio_study/mass_ratio", "1", "[n_mu]",
          "absorber mass over the wheel mode's effective mass"),
        D("mass_ratio_study/dva_mass_kg", "kg", "[n_mu]", "absorber mass"),
        D("mass_ratio_study/dva_stiffness_n_per_m", "N/m", "[n_mu]", "absorber stiffness"),
        D("mass_ratio_study/dva_damping_n_s_per_m", "N s/m", "[n_mu]", "absorber damping"),
        D("mass_ratio_study/frequency_hz", "Hz", "[n_f]", "frequency grid"),
        D("mass_ratio_study/dof_label", "", "[14]", "DOF names", "str"),
        D("mass_ratio_study/acceleration_psd", "(m/s^2)^2/Hz", "[n_mu, n_f, 14]",
          "acceleration PSD per mass ratio"),
        D("mass_ratio_study/band_rms", "m/s^2", "[n_mu, 14]", "RMS over the band"),
        D("mass_ratio_study/wheel_acceleration_psd", "(m/s^2)^2/Hz", "[n_mu, n_f]",
          "acceleration PSD of wheel 1"),
        D("mass_ratio_study/wheel_peak_reduction_db", "dB", "[n_mu]",
          "10 log10(max S_wheel1 baseline / max S_wheel1 with DVA), peaks above 10 Hz"),
        D("mass_ratio_study/reduction_bandwidth_hz", "Hz", "[n_mu]",
          "width of the band around the wheel resonance where the DVA lowers the wheel-1 "
          "PSD by at least the threshold (0: none)"),
        D("mass_ratio_study/reduction_band_hz", "Hz", "[n_mu, 2]",
          "limits of that band (NaN when empty)"),
        D("mass_ratio_study/wheel_band_rms_reduction_db", "dB", "[n_mu]",
          "20 log10 of the wheel-1 band RMS ratio baseline / DVA"),
    ),
    notes="File attributes: `case`, `schema_version`.",
)

POST_LAMB = ResultFile(
    "post.h5", "`post.h5` (the Lamb case)",
    (
        D("receiver_distance_m", "m", "[n_receivers]", "source-receiver distances"),
        D("lamb/time_s", "s", "[n_t]", "sampling times"),
        D("lamb/force_n", "N", "[n_t]", "the downward point force (Ricker pulse)"),
        D("lamb/velocity_fe_m_per_s", "m/s", "[n_t, n_receivers]",
          "FE surface velocity, positive upward"),
        D("lamb/velocity_analytic_m_per_s", "m/s", "[n_t, n_receivers]",
          "closed-form Lamb (Pekeris/Mooney), same band limit as the FE"),
        D("lamb/relative_l2_error", "1", "[n_receivers]",
          "||v_FE - v_analytic|| / ||v_analytic|| over the record"),
        D("lamb/peak_ratio", "1", "[n_receivers]", "FE peak over analytic peak"),
    ),
)

_DVA_COLUMNS = (
    ("location", "", "`bogie`, `rail` or `sleeper`", "str"),
    ("car", "", "car group whose mode the absorber is tuned to: `leading` or `central`", "str"),
    ("mass_kg", "kg", "absorber mass (physical device)", "float"),
    ("stiffness_n_per_m", "N/m", "absorber stiffness (physical device)", "float"),
    ("damping_n_s_per_m", "N s/m", "absorber damping (physical device)", "float"),
    ("mass_ratio", "1", "absorber mass over the target mode's effective mass", "float"),
    ("frequency_hz", "Hz", "absorber natural frequency sqrt(k/m)/(2 pi)", "float"),
    ("peak_reduction_db", "dB", "driving-point FRF peak reduction in the target's lobe (the "
     "tuning's objective band)", "float"),
    ("outside_increase_db", "dB", "largest rise of the driving-point FRF outside the target's "
     "lobe, within f_n/(1+check_band_rel)..f_n(1+check_band_rel), relative to the peak without "
     "absorber (0: none)", "float"),
    ("net_peak_change_db", "dB", "highest driving-point FRF peak in that check band, with over "
     "without the absorber (negative: lower)", "float"),
    ("target_frequency_hz", "Hz", "undamped natural frequency of the target mode", "float"),
    ("effective_mass_kg", "kg", "effective (modal) mass of the target mode at the absorber",
     "float"),
    ("split_frequency_hz_1", "Hz",
     "undamped natural frequency of the lower of the two modes the target splits into",
     "float"),
    ("split_frequency_hz_2", "Hz", "... and of the upper one", "float"),
)

#: ``modes/`` of modes.h5: every mode of the coupled vehicle/track models, by configuration.
_MODE_COLUMNS = (
    ("configuration", "", "car group whose driving wheel is on the defect", "str"),
    ("frequency_hz", "Hz", "undamped natural frequency |lambda| / 2 pi", "float"),
    ("damping_ratio", "1", "-Re(lambda) / |lambda|", "float"),
    ("label", "", "name by shape (docs/theory/modes_dva.md section 4): `car bounce`, "
     "`car pitch`, `bogie bounce`, `bogie pitch`, `axle hop`, `track`", "str"),
    ("car", "", "car of the car group moving most", "str"),
    ("group", "", "car group moving most (front, central, rear)", "str"),
    ("vehicle_energy_fraction", "1", "vehicle share of the mode's kinetic energy", "float"),
    ("named", "", "label of the named mode this mode matches best by MAC, '' if none", "str"),
)

#: ``named_modes/`` of modes.h5: one row per (car group, label), the paper's Table 2 beside.
_NAMED_COLUMNS = (
    ("car", "", "car (leading, central)", "str"),
    ("label", "", "car bounce, bogie bounce, bogie pitch, axle hop", "str"),
    ("frequency_hz", "Hz", "undamped natural frequency of the car group's vehicle on the "
     "equivalent track at its own frequency", "float"),
    ("damping_ratio", "1", "damping ratio of that mode", "float"),
    ("effective_mass_kg", "kg", "effective mass at the bogie absorber point (bogie centre), "
     "whole vehicle (both rails): m_n / |psi_bogie|^2, track motion included", "float"),
    ("mac", "1", "mass-weighted MAC with the best-matching mode of the coupled "
     "vehicle/track model over the car group's body DOFs", "float"),
    ("coupled_frequency_hz", "Hz", "natural frequency of that coupled mode", "float"),
    ("coupled_damping_ratio", "1", "damping ratio of that coupled mode", "float"),
    ("vehicle_energy_fraction", "1", "vehicle share of the named mode's kinetic energy",
     "float"),
    ("paper_frequency_hz", "Hz", "Kouroussis et al. (2019) Table 2 (calibration data)",
     "float"),
    ("paper_damping_ratio", "1", "Kouroussis et al. (2019) Table 2 (calibration data)",
     "float"),
)

MODES = ResultFile(
    "modes.h5", "`modes.h5` (`modes`, `tune-dva`, and `run` when a scenario has a tuned DVA)",
    (
        *(D(f"modes/{c}", u, "[n_modes]", d, t) for c, u, d, t in _MODE_COLUMNS),
        *(D(f"named_modes/{c}", u, "[n_named] (one per car group and label)", d, t)
          for c, u, d, t in _NAMED_COLUMNS),
        *(D(f"dva/{c}", u, "[n_rows]", d, t) for c, u, d, t in _DVA_COLUMNS),
        D("frf/{car}/frequency_hz", "Hz", "[n_f]", "frequency grid"),
        D("frf/{car}/curve", "", "[n_curves]", "`no DVA`, `<location> <mass> kg`", "str"),
        D("frf/{car}/receptance_magnitude_m_per_n", "m/N", "[n_f, n_curves]",
          "driving-point receptance |x/F| at the motor wheel on the defect, without and "
          "with each tuned absorber (the paper's Fig. 7-8)"),
    ),
    notes="The absorber rows in `dva/` are physical device values (see "
          "`docs/theory/modes_dva.md` and `pipeline/modes.py` on the one-rail model's "
          "shares).",
)

_CLM = (
    ("foundation_mass_kg", "kg"), ("foundation_stiffness_n_per_m", "N/m"),
    ("foundation_damping_n_s_per_m", "N s/m"), ("coupling_stiffness_n_per_m", "N/m"),
    ("coupling_damping_n_s_per_m", "N s/m"),
)

CLM = ResultFile(
    "clm.h5", "`clm.h5` (`calibrate-clm`)",
    (
        *(D(f"fit/{k}", u, "scalar", "fitted CLM parameter (per CLM mass of the one-rail "
                                     "model)") for k, u in _CLM),
        *(D(f"case/{k}", u, "scalar", "the case's current [track] value, for comparison")
          for k, u in _CLM),
        D("fit/rms_error", "1", "scalar", "relative RMS misfit over the receptances"),
        D("fit/rms_error_per_receptance", "1", "[n_neighbours + 1]",
          "per receptance (driving point first)"),
        D("receptance/frequency_hz", "Hz", "[n_f]", "frequencies of the fit"),
        D("receptance/soil_real_m_per_n", "m/N", "[n_f, n_neighbours + 1]",
          "the soil's footprint receptances (CLM-scaled target), real part"),
        D("receptance/soil_imag_m_per_n", "m/N", "[n_f, n_neighbours + 1]", "... imaginary part"),
        D("receptance/clm_real_m_per_n", "m/N", "[n_f, n_neighbours + 1]",
          "the fitted CLM's receptances, real part"),
        D("receptance/clm_imag_m_per_n", "m/N", "[n_f, n_neighbours + 1]", "... imaginary part"),
    ),
)

SWEEP = ResultFile(
    "sweep.h5", "`sweep.h5` (`sweep`)",
    (
        D("point", "1", "[n_points]", "point index (dimension scale)", "int"),
        D("receiver_distance_m", "m", "[n_receivers]", "receiver distance (dimension scale)"),
        D("band_centres_hz", "Hz", "[n_bands]",
          "one-third-octave band centre frequency (dimension scale)"),
        D("scenario", "", "[n_points]", "base scenario of each point (when swept)", "str"),
        D("{case_key}", ANY, "[n_points]",
          "swept value of that case key at each point (units of the key; attribute "
          "`coordinate`; `encoding = \"json\"` for whole tables)", "any"),
        D("mtvv_m_per_s", "m/s", "[n_points, n_receivers]",
          "MTVV: maximum 1 s running RMS of the ISO 2631-2 W_m-weighted vertical velocity",
          since=2, renamed_from="weighted_rms_m_per_s"),
        D("ppv_m_per_s", "m/s", "[n_points, n_receivers]", "peak particle velocity (vertical)"),
        D("vdb", "dB re 1e-6 in/s", "[n_points, n_receivers]",
          "FTA (2018) maximum 1 s RMS velocity level"),
        D("third_octave_db", "dB re 1e-9 m/s", "[n_points, n_receivers, n_bands]",
          "one-third-octave velocity levels (energy of the record)"),
        D("peak_contact_force_n", "N", "[n_points]",
          "peak wheel/rail contact force (NaN: forces from a file)"),
        D("absorbers", "", "[n_points]",
          "step-one absorbers used (JSON list: host, body, x_m, model mass, stiffness, "
          "damping, SI units)", "str"),
        D("status", "", "[n_points]", "`done` or `failed`", "str"),
        D("error", "", "[n_points]", "error text of a failed point", "str"),
        D("point_hash", "", "[n_points]", "hash of the point's resolved inputs", "str"),
        D("worker", "", "[n_points]", "worker that evaluated the point", "str"),
        D("wall_time_s", "s", "[n_points]", "evaluation time on its worker(s)"),
    ),
    intro="Per-point measures of a `[sweep]` ([sweeps.md](sweeps.md)); every dataset has the "
          "attribute `dims` naming its dimension scales. Failed points hold NaN.",
    notes="File attributes: `mode`, `keys` (JSON), `grid_shape`, `base_scenario`, "
          "`description`, `n_points`, `n_done`, `n_failed`, `complete`, `case`, `kind`, "
          "`n_points_from_other_code`, `evaluator`, `created_utc`, `git_sha`, "
          "`schema_version`.",
)

OPTIMIZE = ResultFile(
    "optimize.h5", "`optimize.h5` (`optimize-dva`)",
    (
        D("design", "", "[n_designs]",
          "`no_dva` (when a reference exists), `frf_tuned`, `ground_optimized`", "str"),
        D("receiver_distance_m", "m", "[n_receivers]", "receiver distance"),
        D("band_centres_hz", "Hz", "[n_bands]", "one-third-octave band centre"),
        D("stiffness_n_per_m", "N/m", "[n_designs]", "absorber stiffness (NaN for no_dva)"),
        D("damping_n_s_per_m", "N s/m", "[n_designs]", "absorber damping (NaN for no_dva)"),
        D("tuned_frequency_hz", "Hz", "[n_designs]", "sqrt(k/m)/(2 pi)"),
        D("damping_ratio", "1", "[n_designs]", "c / (2 sqrt(k m))"),
        D("objective_db", "dB", "[n_designs]", "the objective (file attribute `objective`)"),
        D("mtvv_m_per_s", "m/s", "[n_designs, n_receivers]",
          "MTVV (maximum 1 s running RMS of the W_m-weighted velocity) per receiver",
          since=2, renamed_from="weighted_rms_m_per_s"),
        D("ppv_m_per_s", "m/s", "[n_designs, n_receivers]", "peak particle velocity"),
        D("third_octave_db", "dB re 1e-9 m/s", "[n_designs, n_receivers, n_bands]",
          "one-third-octave velocity levels"),
        D("peak_contact_force_n", "N", "[n_designs]", "peak contact force"),
        D("gain_db", "dB", "[n_receivers]",
          "20 log10(MTVV of frf_tuned / MTVV of ground_optimized)"),
        D("history/batch", "1", "[n_candidates]", "parallel batch of each candidate", "int"),
        D("history/stiffness_n_per_m", "N/m", "[n_candidates]", "candidate stiffness"),
        D("history/damping_n_s_per_m", "N s/m", "[n_candidates]", "candidate damping"),
        D("history/objective_db", "dB", "[n_candidates]", "its objective (inf: failed)"),
    ),
    intro="FRF-tuned versus ground-optimized absorber ([sweeps.md](sweeps.md)); datasets "
          "carry `dims`.",
    notes="File attributes: `location`, `mass_kg`, `scenario`, `reference`, `objective`, "
          "`method`, `message`, `n_full_evaluations`, `n_requested`, "
          "`n_points_from_other_code`, `start`, `wall_time_s`, `frf_uniform`, `case`, "
          "`evaluator`, `complete`, `schema_version`.",
)

#: Every result file, in the order of ``docs/results.md``.
FILES: tuple[ResultFile, ...] = (VEHICLE_TRACK, SOIL, POST_TRAM, POST_AXLE, POST_LAMB, MODES,
                                 CLM, SWEEP, OPTIMIZE)


def file_names() -> set[str]:
    """Names of the declared result files."""
    return {f.name for f in FILES}


def columns(file_name: str, group: str) -> tuple[tuple[str, str, str], ...]:
    """``(name, units, description)`` of the datasets directly under ``group`` of a result
    file, in declared order (for writers and readers of table-like groups)."""
    prefix = group.strip("/") + "/"
    out = []
    for rf in FILES:
        if rf.name == file_name:
            for ds in rf.datasets:
                rest = ds.path[len(prefix):] if ds.path.startswith(prefix) else ""
                if rest and "/" not in rest:
                    out.append((rest, ds.units, ds.description))
    return tuple(out)


_SEGMENT = {"case_key": r"[^/]*\.[^/]*"}


@cache
def _pattern(path: str) -> re.Pattern[str]:
    parts = re.split(r"(\{[a-z_]+\})", path)
    regex = "".join(_SEGMENT.get(p[1:-1], "[^/]+") if p.startswith("{") else re.escape(p)
                    for p in parts)
    return re.compile(regex + r"\Z")


def lookup(file_name: str, path: str) -> Dataset | None:
    """The declaration of dataset ``path`` (its current name) in result file ``file_name``."""
    path = path.strip("/")
    for rf in FILES:
        if rf.name == file_name:
            for ds in rf.datasets:
                if _pattern(ds.path).match(path):
                    return ds
    return None


def old_path(file_name: str, path: str) -> str | None:
    """The name a current dataset had in schema-1 files (``None`` when not renamed)."""
    ds = lookup(file_name, path)
    if ds is None or not ds.renamed_from:
        return None
    new_parts, old_parts = ds.path.split("/"), ds.renamed_from.split("/")
    got = path.strip("/").split("/")
    values = {p: g for p, g in zip(new_parts, got, strict=False) if p.startswith("{")}
    return "/".join(values.get(p, p) for p in old_parts)


_KINDS = {"float": "fiuc", "int": "iu", "bool": "b", "str": "OSU", "any": "biufcOSU"}


def declared(file_name: str, path: str, units: str, dtype_kind: str) -> Dataset:
    """The declaration a writer must follow, checked.

    Raises
    ------
    SchemaError
        When ``path`` is not declared for ``file_name``, or declared with other units or
        another kind of data.
    """
    ds = lookup(file_name, path)
    if ds is None:
        raise SchemaError(
            f"{file_name}: dataset '{path}' is not declared in the results contract: add a "
            "Dataset entry to pipeline/schema.py (path, units, shape, description, since) "
            "and regenerate docs/results.md (python -m pipeline.schema > docs/results.md)")
    if ds.units != ANY and units != ds.units:
        raise SchemaError(f"{file_name}: dataset '{path}' written with units {units!r}: the "
                          f"contract declares {ds.units!r} (pipeline/schema.py)")
    if ds.units == ANY and units is None:
        raise SchemaError(f"{file_name}: dataset '{path}' needs a units attribute")
    if dtype_kind not in _KINDS[ds.dtype]:
        raise SchemaError(f"{file_name}: dataset '{path}' written as numpy kind "
                          f"{dtype_kind!r}: the contract declares {ds.dtype}")
    return ds


# --- docs/results.md ------------------------------------------------------------------------

INTRO = """# Results contract: the files a run writes

<!-- Generated from pipeline/schema.py: python -m pipeline.schema > docs/results.md -->

A run writes its outputs into `cases/<name>/outputs/` (or `--out DIR`). The folder appears only
when the run has completed: the run writes into a hidden `.<outputs>.partial-<pid>` folder
beside it and swaps it in at the end; an error or Ctrl-C removes the partial folder and leaves
the previous outputs as they were. Study files (`sweep.h5`, `optimize.h5`, the point store)
are each written atomically (a temporary file beside the target, renamed onto it).

Conventions, for every HDF5 file:

- SI units; every dataset has a `units` attribute (`"1"` for dimensionless, `""` for labels)
  and a `description` attribute (the meaning below).
- Time on axis 0; the time vector is uniform.
- Forces on the ground are **positive downward**; ground velocities are **positive upward**.
- Ground-plane coordinates: `x` along the track, `y` across it; the defect is at `x = 0`
  unless the case moves it (`defect.x_m`); the track axis is `y = 0`.
- Strings are UTF-8 variable-length string datasets.
- The file attribute `schema_version` is the version of this contract the file follows
  (now {version}); the column *since* gives the version that introduced a dataset under its
  name. Files of older versions stay readable: readers map the old names
  (`pipeline.h5io.dataset`), listed with the datasets they became.
- A NaN in a numeric dataset is allowed only where the dataset's `nan_means` attribute (or
  its meaning below) says what it means.

## Layout of `outputs/`

{layout}

A full `run` replaces the step files but carries `clm.h5`, `sweep.h5`, `sweep_points/` and
`optimize.*` over from the previous `outputs/` (they are results of other commands).
"""


#: The files of ``outputs/``: (path, written by, content).
LAYOUT = (
    ("`resolved_case.toml`", "every run",
     "every parameter with the value used (defaults filled in), the scenarios"),
    ("`provenance.json`", "every run",
     "git sha and dirty flag, package versions, Python, platform, command, seeds, start/end "
     "time (UTC), wall time per step and step details (mesh sizes, time steps, workers, "
     "per-scenario timings, shared inputs); `run_conditions`: `coarse`, `overrides` (every "
     "`--set`), `band_limit_hz` (per scenario), `band_limit_resolved_hz` (per "
     "transfer-function key), `left_out_force_share` (per scenario and receiver, where not 0), "
     "`receivers_relative_to`, `warnings` (sentences for the report's banner; see the user "
     "guide)"),
    ("`scenarios/<scenario>/vehicle_track.h5`", "step `vehicle_track`",
     "step one, one file per scenario"),
    ("`scenarios/<scenario>/soil.h5`", "step `soil`", "step two, one file per scenario"),
    ("`soil.h5`, `post.h5`", "the Lamb case", "FE against the analytic solution"),
    ("`post.h5`", "step `post` (`axle_dva` for the axle-DVA case)",
     "post-processed quantities of all scenarios"),
    ("`modes.h5`", "`modes`, `tune-dva`, and `run` when a scenario has a tuned DVA",
     "modes and tuned absorbers"),
    ("`figures/*.png`", "step `post`", "figures"),
    ("`report.md`, `report.html`", "step `post`",
     "the report (`report.html` is self-contained)"),
    ("`clm.h5`", "`calibrate-clm`", "the CLM foundation fitted to the soil"),
    ("`sweep.h5`, `sweep_points/`", "`sweep`",
     "swept coordinates and per-point measures ([sweeps.md](sweeps.md))"),
    ("`optimize.h5`, `optimize.md`", "`optimize-dva`",
     "FRF-tuned versus ground-optimized absorber ([sweeps.md](sweeps.md))"),
)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def markdown() -> str:
    """``docs/results.md``: the layout, the conventions and every declared dataset."""
    table = "\n".join(["| path | written by | content |", "|---|---|---|",
                       *(f"| {a} | {b} | {c} |" for a, b, c in LAYOUT)])
    out = [INTRO.replace("{version}", str(SCHEMA_VERSION)).replace("{layout}", table)]
    for rf in FILES:
        out.append(f"## {rf.title}\n")
        if rf.intro:
            out.append(rf.intro + "\n")
        out.append("| dataset | shape | units | since | meaning |")
        out.append("|---|---|---|---|---|")
        for ds in rf.datasets:
            path = ds.path.replace("{", "<").replace("}", ">")
            units = "(of the key)" if ds.units == ANY else ds.units
            meaning = ds.description
            if ds.dtype in ("int", "bool", "str"):
                meaning += f" ({'strings' if ds.dtype == 'str' else ds.dtype})"
            if ds.renamed_from:
                old = ds.renamed_from.replace("{", "<").replace("}", ">")
                meaning += f"; schema {ds.since - 1} and older: `{old}`"
            out.append(f"| `{path}` | {ds.shape} | {_cell(units)} | {ds.since} | "
                       f"{_cell(meaning)} |")
        out.append("")
        if rf.notes:
            out.append(rf.notes + "\n")
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    sys.stdout.write(markdown())
