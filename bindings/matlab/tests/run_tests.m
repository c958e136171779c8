function run_tests(vectors_json)
%RUN_TESTS Octave/MATLAB tests of the +otforce package: the shared test vectors
%   (tests/data/vectors.json, to its tolerances), calibration on the synthetic data of
%   tests/data, the trap, teleop, vision, a rig session to binding, the position detector
%   of the drivers library, the errors and the handle table. Exits with status 1
%   on the first failure when run non-interactively.
v = jsondecode(fileread(vectors_json));
data = fileparts(vectors_json);
tests = {@() test_physics(v), @() test_field(v), @() test_fixture(v), @test_errors, ...
         @test_handles, @test_queries, @() test_learning(v), @() test_metrics(v), ...
         @() test_calibration(data), @test_trap, @test_teleop, @test_vision, @test_session, ...
         @test_session_rules, @test_detector};
names = {'physics vectors', 'field vectors', 'fixture vectors', 'errors', 'handles', 'queries', ...
         'learning vectors', 'metrics vectors', 'calibration', 'trap', 'teleop', 'vision', ...
         'session to binding', 'session rules', 'detector'};
failed = 0;
for k = 1:numel(tests)
  try
    tests{k}();
    printf('ok   %s\n', names{k});
  catch e
    printf('FAIL %s: %s\n', names{k}, e.message);
    failed = failed + 1;
  end
end
printf('%d of %d tests passed\n', numel(tests) - failed, numel(tests));
if failed > 0
  exit(1);
end
end

function close_to(actual, expected, tol, what)
actual = actual(:); expected = expected(:);
if numel(actual) ~= numel(expected) || any(abs(actual - expected) > tol.relative * abs(expected) + tol.absolute)
  error('%s: got %s, expected %s', what, mat2str(actual', 17), mat2str(expected', 17));
end
end

function test_physics(v)
p = v.physics; t = v.tolerance;
for c = p.water_viscosity'
  close_to(otforce.water_viscosity(c.temperature_c), c.viscosity_pa_s, t, 'water_viscosity');
end
for c = p.stokes_drag'
  close_to(otforce.stokes_drag(c.radius_um, c.viscosity_pa_s), c.drag_pN_s_per_um, t, 'stokes_drag');
end
motions = {'parallel', 'perpendicular'};
for c = p.wall_factor'
  close_to(otforce.wall_factor(c.radius_um, c.height_um, motions{c.motion + 1}), c.factor, t, 'wall_factor');
end
for c = p.escape_force'
  close_to(otforce.escape_force(c.escape_speed_um_s, c.radius_um, c.viscosity_pa_s), c.force_pN, t, 'escape_force');
end
for c = p.max_safe_speed'
  close_to(otforce.max_safe_speed(c.bulk_escape_speed_um_s, c.radius_um, c.height_um), c.speed_um_s, t, 'max_safe_speed');
end
end

function [s, f, g] = build(spec)
s = otforce.scene_new();
for k = 1:numel(spec.spheres)
  sp = spec.spheres(k);
  otforce.add_sphere(s, sp.id, sp.role, sp.center_um, sp.radius_um);
end
otforce.set_trapped(s, spec.trapped);
if isfield(spec, 'goal_um')
  otforce.set_goal(s, spec.goal_um);
end
if isfield(spec, 'pattern')
  otforce.set_pattern(s, spec.pattern.anchor, spec.pattern.angles_deg);
  otforce.select_site(s, spec.site + 1);   % vectors.json counts sites from 0, MATLAB from 1
end
otforce.commit(s);
f = otforce.frames_new();
g = otforce.guidance_new(s, f);
end

function test_field(v)
[s, f, g] = build(v.field.scene);
cases = v.field.cases;
pts = [cases.point_um]';
[F, U] = otforce.field(g, pts);
for k = 1:numel(cases)
  close_to(F(k, :), cases(k).force_N, v.tolerance, sprintf('field force %d', k));
  close_to(U(k), cases(k).potential_N_mm, v.tolerance, sprintf('potential %d', k));
end
otforce.guidance_free(g); otforce.frames_free(f); otforce.scene_free(s);
end

function test_fixture(v)
x = v.fixture;
[s, f, g] = build(x.scene);
otforce.engage(g, x.engage_s);
c = otforce.constants();
for k = 1:numel(x.cases)
  r = otforce.evaluate(g, x.cases(k).trapped_um, x.stylus_velocity_mm_s, x.time_s);
  close_to(r.fixture_N, x.cases(k).fixture_N, v.tolerance, sprintf('fixture %d', k));
  close_to(r.field_N, x.cases(k).field_N, v.tolerance, sprintf('field %d', k));
  close_to(r.total_N, x.cases(k).total_N, v.tolerance, sprintf('total %d', k));
  assert(logical(bitand(r.flags, c.GUIDANCE_FIXTURE_ACTIVE)) == any(x.cases(k).fixture_N ~= 0));
end
otforce.guidance_free(g); otforce.frames_free(f); otforce.scene_free(s);
end

function expect_error(fn, id, fragment)
try
  fn();
catch e
  assert(strcmp(e.identifier, id), 'identifier %s, expected %s (%s)', e.identifier, id, e.message);
  assert(~isempty(strfind(e.message, fragment)), 'message "%s" lacks "%s"', e.message, fragment);
  return;
end
error('no error; expected %s', id);
end

function test_errors()
expect_error(@() otforce.wall_factor(1.75, 1.5), 'otforce:E_DOMAIN', ...
             'otf_physics_wall_factor: height_um (1.5) must exceed radius_um (1.75)');
expect_error(@() otforce.water_viscosity(NaN), 'otforce:E_INVALID_ARG', 'temperature_c');
expect_error(@() otforce.water_viscosity('20'), 'otforce:bad_argument', 'real double scalar');
expect_error(@() otforce.water_viscosity([20 30]), 'otforce:bad_argument', 'real double scalar');
expect_error(@() otforce.wall_factor(1, 2, 'sideways'), 'otforce:bad_argument', 'sideways');
expect_error(@() otforce_mex('nonsense'), 'otforce:bad_command', 'unknown command ''nonsense''');
expect_error(@() otforce_mex('physics_stokes_drag', 1), 'otforce:bad_argument', 'takes 2 to 2 arguments');
expect_error(@() otforce.frames_new(struct('pixel_size', 1)), 'otforce:bad_argument', ...
             'unknown option ''pixel_size''; the options are pixel_size_um');
expect_error(@() otforce.frames_new(struct('pixel_size_um', -1)), 'otforce:E_DOMAIN', 'pixel_size_um');
s = otforce.scene_new();
% The message comes from the scene handle's own copy.
expect_error(@() otforce.add_sphere(s, 1, 3, [0 0 0], 1), 'otforce:E_INVALID_ARG', 'otf_scene_add_sphere: role is 3');
expect_error(@() otforce.add_sphere(s, 1.5, 0, [0 0 0], 1), 'otforce:bad_argument', 'whole number');
expect_error(@() otforce.add_sphere(s, 1, 0, [0 0], 1), 'otforce:bad_argument', 'center_um must be a real double 3-vector');
expect_error(@() otforce.add_sphere(s, 1, 0, [0 0 1i], 1), 'otforce:bad_argument', 'center_um');
expect_error(@() otforce.select_site(s, 0), 'otforce:bad_argument', '>= 1');
f = otforce.frames_new();
g = otforce.guidance_new(s, f);
expect_error(@() otforce.field(g, [0 0 0]), 'otforce:E_INVALID_ARG', 'no trapped sphere');
expect_error(@() otforce.field(g, [0 0]), 'otforce:bad_argument', 'N-by-3');
expect_error(@() otforce.guidance_new(s, f, struct('alpha', 1)), 'otforce:bad_argument', 'alpha_N_per_mm');
otforce.guidance_free(g); otforce.frames_free(f); otforce.scene_free(s);
end

function test_handles()
s = otforce.scene_new();
f = otforce.frames_new();
expect_error(@() otforce.commit(f), 'otforce:bad_argument', 'is a frames handle; a scene handle is needed');
expect_error(@() otforce.commit(12345), 'otforce:bad_argument', 'not an open otforce handle');
expect_error(@() otforce.commit(-1), 'otforce:bad_argument', 'not an open otforce handle');
otforce.scene_free(s);
expect_error(@() otforce.scene_free(s), 'otforce:bad_argument', 'not an open otforce handle');
expect_error(@() otforce.commit(s), 'otforce:bad_argument', 'not an open otforce handle');
% A freed slot is reused under a new id: the old id stays dead.
s2 = otforce.scene_new();
assert(s2 ~= s);
expect_error(@() otforce.commit(s), 'otforce:bad_argument', 'not an open otforce handle');
otforce.commit(s2);
% The guidance keeps what it needs of the scene and frames.
otforce.add_sphere(s2, 1, 1, [0 0 0], 1.75); otforce.set_trapped(s2, 1); otforce.set_goal(s2, [5 0 0]);
otforce.commit(s2);
g = otforce.guidance_new(s2, f);
otforce.scene_free(s2); otforce.frames_free(f);
[F, ~] = otforce.field(g, [1 0 0]);
assert(F(1) > 0);
otforce.guidance_free(g);
% Clearing the MEX file frees every open handle; their ids stay dead afterwards.
kept = otforce.scene_new();
clear otforce_mex
expect_error(@() otforce.commit(kept), 'otforce:bad_argument', 'not an open otforce handle');
% Thousands of handles made and freed: the table does not fill up.
for k = 1:5000
  otforce.frames_free(otforce.frames_new());
end
end

function s = paper_scene()
% An anchor and the trapped mobile sphere, binding sites at 0 and 180 deg, the first selected.
c = otforce.constants();
s = otforce.scene_new();
otforce.add_sphere(s, 1, c.ROLE_ANCHOR, [20 20 1.9], 1.845);
otforce.add_sphere(s, 2, c.ROLE_MOBILE, [35 12 1.9], 1.75);
otforce.set_trapped(s, 2);
otforce.set_pattern(s, 1, [0 180]);
otforce.select_site(s, 1);
otforce.commit(s);
end

function test_queries()
c = otforce.constants();
s = paper_scene();
sites = otforce.binding_sites(s);
close_to(sites(1, :), [23.595 20 1.9], struct('relative', 1e-12, 'absolute', 1e-12), 'site');
[ids, depth, normal] = otforce.contacts(s, [23 20 1.9], 1.75);
assert(isequal(ids, 1) && abs(depth - 0.595) < 1e-12 && norm(normal - [1 0 0]) < 1e-12);
f = otforce.frames_new();
assert(abs(otforce.frames_scale(f, c.FRAME_HAPTIC_MM, c.FRAME_SAMPLE_UM) - 0.6) < 1e-15);
px = otforce.frames_convert(f, c.FRAME_SAMPLE_UM, c.FRAME_IMAGE_PX, [1 2 3; 4 5 6]);
assert(max(abs(px(:) - [5; 20; 10; 25; 15; 30])) < 1e-12);
g = otforce.guidance_new(s, f, struct('force_max_N', 1.5));
o = otforce.guidance_options(g);
assert(o.force_max_N == 1.5 && o.alpha_N_per_mm == 0.007);
plan = otforce.plan_path(g, [35 12 1.9]);
assert(plan.outcome == c.PLAN_REACHED || plan.outcome == c.PLAN_DETOURED);
assert(norm(plan.end_um - sites(1, :)) <= 1.0 && size(plan.points_um, 2) == 3);
gov = otforce.governor_new([10 10 10], struct('max_speed_um_s', 40));
[stage, flags] = otforce.governor_step(gov, [20 10 10], 0.001);
assert(abs(stage(1) - 10.04) < 1e-12 && bitand(flags, c.GOVERNOR_SPEED_LIMITED));
otforce.governor_free(gov); otforce.guidance_free(g); otforce.frames_free(f); otforce.scene_free(s);
end

function test_learning(v)
l = v.learning;
assert(numel(l.cases) >= 6);
for k = 1:numel(l.cases)
  c = l.cases(k);
  fit = otforce.fit_learning_curve(c.trial, c.value, l.relative_tolerance);
  assert(fit.converged == 1, 'case %d did not converge', k);
  for key = {'a', 'b', 'c', 'a_err', 'b_err', 'c_err', 'r2', 'rms_residual', 'steady_state_x'}
    close_to(fit.(key{1}), c.(key{1}), l.tolerance, sprintf('learning case %d %s', k, key{1}));
  end
  assert(fit.steady_state_trial == c.steady_state_trial);
end
expect_error(@() otforce.fit_learning_curve([1 2 3], [1 2 3]), 'otforce:E_DOMAIN', 'otf_learning_fit_curve');
expect_error(@() otforce.fit_learning_curve([1 2 3 4], [1 2 3]), 'otforce:bad_argument', 'one length');
expect_error(@() otforce.fit_learning_curve([1 2; 3 4], [1 2; 3 4]), 'otforce:bad_argument', 'vector');
end

function test_metrics(v)
m = v.metrics;
s = build(m.scene);
bound = 0;
for k = 1:numel(m.cases)
  c = m.cases(k);
  xyz = reshape(c.trapped_xyz_um, [], 3);   % one sample decodes as a 1-by-3 row
  got = otforce.trial_metrics(s, c.t_s, xyz);
  for key = fieldnames(c.metrics)'
    close_to(got.(key{1}), c.metrics.(key{1}), v.tolerance, sprintf('metrics case %d %s', k, key{1}));
  end
  bound = bound + got.bound;
end
assert(bound > 0 && bound < numel(m.cases));
expect_error(@() otforce.trial_metrics(s, [1 0], [0 0 0; 1 1 1]), 'otforce:E_INVALID_ARG', 't_s must increase');
expect_error(@() otforce.trial_metrics(s, [0 1 2], [0 0 0; 1 1 1]), 'otforce:bad_argument', 'one length');
otforce.scene_free(s);
end

function c = columns(file)
% A CSV with a header as a struct of columns; an empty cell (a lost bead) is NaN.
names = strsplit(strtrim(fgetl_of(file)), ',');
x = dlmread(file, ',', 1, 0, 'emptyvalue', NaN);
for k = 1:numel(names)
  c.(names{k}) = x(:, k);
end
end

function line = fgetl_of(file)
fid = fopen(file, 'r');
line = fgetl(fid);
fclose(fid);
end

function test_calibration(data)
r = columns(fullfile(data, 'ramps.csv'));
% The example data's bead, water and working height (tests/data/README.md).
rig = struct('radius_um', 1.75, 'temperature_c', 20, 'working_height_um', 1.925);
[fit, per_ramp] = otforce.escape_calibrate(r.ramp, r.t_s, r.stage_velocity_um_s, r.offset_x_um, r.offset_y_um, rig);
assert(fit.converged == 1 && fit.ramp_count == 20 && numel(per_ramp) == 20);
assert(abs(fit.escape_force_pN - 3.3) <= 3 * fit.escape_force_err_pN, 'escape force %g', fit.escape_force_pN);
assert(abs(fit.stiffness_pN_per_um - 10) <= 3 * fit.stiffness_err_pN_per_um, 'stiffness %g', fit.stiffness_pN_per_um);
c = otforce.constants();
logistic = otforce.escape_calibrate(r.ramp, r.t_s, r.stage_velocity_um_s, r.offset_x_um, r.offset_y_um, ...
                                    setfield(rig, 'distribution', c.ESCAPE_LOGISTIC));
assert(abs(logistic.escape_velocity_um_s / fit.escape_velocity_um_s - 1) < 0.05);
t = otforce.escape_trap_options(fit, rig, struct('stiffness_z_pN_per_um', 3));
expect_error(@() otforce.escape_trap_options(fit), 'otforce:bad_argument', 'working_height_um');
assert(t.stiffness_x_pN_per_um == fit.stiffness_pN_per_um && t.escape_force_pN == fit.escape_force_pN);
eo = otforce.escape_options();
assert(t.stiffness_z_pN_per_um == 3 && t.height_um == eo.working_height_um);
expect_error(@() otforce.escape_calibrate([0 0], [0 1], [0 1], [0 0], [0 0], rig), 'otforce:E_DOMAIN', 'otf_escape_calibrate');
expect_error(@() otforce.escape_calibrate([0.5 0], [0 1], [0 1], [0 0], [0 0], rig), 'otforce:bad_argument', 'whole numbers');
% No safe default for the bead, the water or the working height.
expect_error(@() otforce.escape_calibrate(r.ramp, r.t_s, r.stage_velocity_um_s, r.offset_x_um, r.offset_y_um), ...
             'otforce:bad_argument', 'radius_um, temperature_c, working_height_um');
expect_error(@() otforce.escape_calibrate(r.ramp, r.t_s, r.stage_velocity_um_s, r.offset_x_um, r.offset_y_um, ...
                                          rmfield(rig, 'temperature_c')), 'otforce:bad_argument', 'must set temperature_c');
expect_error(@() otforce.escape_calibrate(r.ramp, r.t_s, r.stage_velocity_um_s, r.offset_x_um, r.offset_y_um, ...
                                          setfield(rig, 'radius', 1)), 'otforce:bad_argument', 'radius_um');
h = columns(fullfile(data, 'heights.csv'));
[hf, residuals] = otforce.height_fit(1.75, h.nominal_height_um, h.escape_velocity_um_s);
assert(hf.converged == 1 && abs(hf.height_offset_um - 1.6) <= 3 * hf.height_offset_err_um);
assert(abs(hf.bulk_escape_velocity_um_s - 100) <= 3 * hf.bulk_escape_velocity_err_um_s);
assert(abs(sqrt(mean(residuals .^ 2)) - hf.rms_residual_um_s) < 1e-9 * hf.rms_residual_um_s);
trace = columns(fullfile(data, 'trace.csv'));
x = trace.x_um;
bead = struct('radius_um', 1.75, 'temperature_c', 20);
p = otforce.psd_calibrate(x, 5000, bead);
assert(p.converged == 1 && abs(p.corner_frequency_hz - 48.2) <= 3 * p.corner_frequency_err_hz);
assert(abs(p.stiffness_pN_per_um - 10) <= 3 * p.stiffness_err_pN_per_um);
assert(p.is_calibration == 1 && p.chi2_per_dof > 0.8 && p.chi2_per_dof < 1.2 && p.backing_percent > 1);
k = otforce.constants();
pv = otforce.psd_calibrate(x / 0.5, 5000, setfield(bead, 'units', k.PSD_UNITS_VOLTS));
assert(abs(pv.displacement_sensitivity_um_per_V - 0.5) <= 3 * pv.displacement_sensitivity_err_um_per_V);
assert(abs(pv.force_sensitivity_pN_per_V - pv.displacement_sensitivity_um_per_V * pv.stiffness_pN_per_um) < 1e-9 * pv.force_sensitivity_pN_per_V);
[f, power, model] = otforce.psd_spectrum(x, 5000, setfield(bead, 'block_length', 2048));
assert(numel(f) == 1023 && numel(power) == 1023 && all(model > 0) && all(diff(f) > 0));
po = otforce.psd_options(struct('block_length', 2048));
assert(po.block_length == 2048);
expect_error(@() otforce.psd_calibrate(x(1:100), 5000, bead), 'otforce:E_DOMAIN', 'otf_psd_calibrate');
expect_error(@() otforce.psd_calibrate(x, 5000), 'otforce:bad_argument', 'radius_um, temperature_c');
expect_error(@() otforce.psd_spectrum(x, 5000, struct('radius_um', 2)), 'otforce:bad_argument', 'temperature_c');
end

function test_trap()
t = otforce.trap_new(struct('stiffness_x_pN_per_um', 10, 'escape_force_pN', 3.3));
o = otforce.trap_options(t);
assert(o.escape_force_pN == 3.3 && o.radius_um == 1.75);
x = linspace(0, 1.5, 301)';
f = otforce.restoring_force(t, [x, 0 * x, 0 * x]);
assert(abs(-min(f(:, 1)) - 3.3) < 1e-3 && abs(f(2, 1) + 10 * x(2)) < 1e-3 * 10 * x(2));
assert(otforce.trap_escaped(t, [1.5 0 0]) && ~otforce.trap_escaped(t, [0.1 0 0]));
drag = otforce.trap_drag(t, [1 0 0]);
assert(abs(drag(1) - 6 * pi * otforce.water_viscosity(20) * 1.75) < 1e-12);
% Seeded steps: one seed, one trajectory; equipartition on the tail (physics.md section 6).
u = otforce.trap_new();
otforce.trap_seed(t, 11); otforce.trap_seed(u, 11);
d = [0 0 0]; e = [0 0 0]; xs = zeros(4000, 1);
for k = 1:4000
  d = otforce.trap_step(t, d, [0 0 0], 2e-4);
  e = otforce.trap_step(u, e, [0 0 0], 2e-4);
  xs(k) = d(1);
end
assert(isequal(d, e));
kT = 1.380649e-23 * 293.15 * 1e18;
assert(abs(var(xs(501:end)) / (kT / 10) - 1) < 0.35, 'variance %g', var(xs(501:end)));
expect_error(@() otforce.trap_step(t, [0 0 0], [0 0 0], 1), 'otforce:E_DOMAIN', 'otf_trap_step');
expect_error(@() otforce.trap_seed(t, -1), 'otforce:bad_argument', 'whole number');
otforce.trap_free(t); otforce.trap_free(u);
expect_error(@() otforce.trap_step(t, [0 0 0], [0 0 0], 1e-4), 'otforce:bad_argument', 'not an open otforce handle');
end

function test_teleop()
c = otforce.constants();
s = paper_scene();
f = otforce.frames_new();
g = otforce.guidance_new(s, f);
gov = otforce.governor_new([40 40 40]);
tele = otforce.teleop_new(g, gov, f, struct('beam_camera_um', [75 52 41.9]));
otforce.teleop_engage(tele, [0 0 0], 0);
out = otforce.teleop_tick(tele, struct('time_s', 0.001, 'stylus_mm', [0 0 0]));
assert(bitand(out.flags, c.TELEOP_ENGAGED) ~= 0);
assert(norm(out.trapped_um - ([75 52 41.9] - 40)) < 1e-12);
moved = otforce.teleop_tick(tele, struct('time_s', 0.002, 'stylus_mm', [1e-3 0 0]));
assert(moved.trapped_um(1) > out.trapped_um(1));
stale = otforce.teleop_tick(tele, struct('time_s', 0.003, 'stylus_mm', [1e-3 0 0], 'haptic_age_s', 1));
assert(bitand(stale.flags, c.TELEOP_FAULTED) ~= 0 && isequal(stale.force_N, [0 0 0]));
expect_error(@() otforce.teleop_tick(tele, struct('time', 1)), 'otforce:bad_argument', 'time_s');
otforce.teleop_disengage(tele);
% No default beam position.
expect_error(@() otforce.teleop_new(g, gov, f, struct()), 'otforce:E_INVALID_ARG', 'beam_camera_um is not set');
% A teleop keeps its guidance and governor alive (common.h, "Ownership").
otforce.governor_free(gov); otforce.guidance_free(g);
otforce.teleop_engage(tele, [0 0 0], 0.004);
out = otforce.teleop_tick(tele, struct('time_s', 0.005, 'stylus_mm', [0 0 0]));
assert(bitand(out.flags, c.TELEOP_ENGAGED) ~= 0);
otforce.teleop_free(tele); otforce.frames_free(f); otforce.scene_free(s);
end

function test_vision()
c = otforce.constants();
truth = [40.3 50.7 9.0 c.SPHERE_MOBILE; 90.2 60.1 8.5 c.SPHERE_ANCHOR; 60.0 110.4 9.5 c.SPHERE_MOBILE];
frame = otforce.vision_render(truth, 160, 160, struct('snr', 50));
assert(isa(frame, 'uint16') && isequal(size(frame), [160 160]));
found = otforce.vision_detect(frame);
assert(numel(found) == 3, 'three spheres, not %d', numel(found));
for k = 1:3
  d = ([found.x_px] - truth(k, 1)).^2 + ([found.y_px] - truth(k, 2)).^2;
  [~, j] = min(d);
  close_to(found(j).x_px, truth(k, 1), struct('relative', 0, 'absolute', 0.1), 'x_px');
  close_to(found(j).y_px, truth(k, 2), struct('relative', 0, 'absolute', 0.1), 'y_px');
  close_to(found(j).radius_px, truth(k, 3), struct('relative', 0, 'absolute', 0.2), 'radius_px');
  assert(found(j).kind == truth(k, 4), 'kind of sphere %d', k);
end
% without a fit: the same spheres, each flagged unfitted (OTF_SPHERE_NO_FIT, 4)
radial = otforce.vision_detect(frame, struct('refine', c.REFINE_RADIAL));
assert(numel(radial) == 3, 'three spheres without a fit, not %d', numel(radial));
assert(all(bitand([radial.flags], 4) ~= 0), 'flagged unfitted');
expect_error(@() otforce.vision_detect(frame, struct('refine', 2)), 'otforce:E_INVALID_ARG', 'refine');
empty = otforce.vision_detect(uint8(10 * ones(64, 64)));
assert(isempty(empty));
expect_error(@() otforce.vision_detect(ones(8, 8)), 'otforce:bad_argument', 'uint8 or uint16');
expect_error(@() otforce.vision_detect(frame, struct('min_radius_px', 20, 'max_radius_px', 10)), ...
             'otforce:E_DOMAIN', 'radius range');
end

% --- the rig session (otforce/session.h) -------------------------------------------------

% The simulated rig around a session: the library's trap model holds the bead, the stage
% follows its targets with a 2 ms lag, the synthetic camera renders the anchor, an obstacle
% and the bead, and frames arrive 80 ms after their exposure.
function frame = rig_render(stage, offset, seed)
px = 0.2; beam = [16 16 41.925];
spheres = [([-24 -36] + stage(1:2)) / px, 1.845 / px, 1;
           ([-20 -30] + stage(1:2)) / px, 1.8 / px, 2;
           (beam(1:2) + offset(1:2)) / px, 1.75 / px, 2];
frame = otforce.vision_render(spheres, 160, 160, struct('noise', 1));
end

function test_session()
c = otforce.constants();
beam = [16 16 41.925]; start = [40 40 40];
trap = otforce.trap_new(struct('height_um', 1.925)); otforce.trap_seed(trap, 3);
s = otforce.session_new(start, struct('beam_camera_um', beam));
stage = start; offset = [0 0 0]; t = 50;
for k = 1:3
  otforce.session_tick(s, struct('time_s', t));
  otforce.session_frame(s, rig_render(stage, offset, k), t);
  t = t + 0.033;
end
spheres = otforce.session_spheres(s);
assert(numel(spheres) == 3);
anchor = spheres([spheres.role] == c.ROLE_ANCHOR);
assert(numel(anchor) == 1);
otforce.session_set_binding(s, anchor.id, 90);
scene = otforce.session_scene(s);
site = otforce.binding_sites(scene);
otforce.scene_free(scene);
assert(abs(site(2) - (-36 + 1.845 + 1.75)) < 0.1);
aim = site(1:2) + 0.05 * ([-24 -36] - site(1:2)) / 3.595;
from = [-24 -24];
pending = {}; pending_t = []; bound = false; t0 = t;
for tick = 0:9999
  progress = min(1, tick * 0.001 * 12 / norm(aim - from));
  in = struct('time_s', t, 'stylus_mm', [progress * (aim - from) / 0.6, 0], ...
              'buttons', double(tick >= 5 && tick < 40));
  if mod(tick, 100) == 0
    measured = stage; measured_t = t;
  end
  in.stage_measured_um = measured; in.stage_measured_age_s = t - measured_t; in.stage_measured = 1;
  out = otforce.session_tick(s, in);
  assert(norm(out.force_N) <= 2 + 1e-12);
  before = stage;
  stage = stage + (out.stage_target_um - stage) * (1 - exp(-0.001 / 0.002));
  offset = otforce.trap_step(trap, offset, (stage - before) / 0.001, 0.001);
  t = t + 0.001;
  if mod(tick, 33) == 0
    pending{end + 1} = rig_render(stage, offset, 1000 + tick); pending_t(end + 1) = t;
  end
  if ~isempty(pending_t) && t >= pending_t(1) + 0.080
    otforce.session_frame(s, pending{1}, pending_t(1));
    pending(1) = []; pending_t(1) = [];
  end
  events = otforce.session_events(s);
  assert(~any([events.kind] == c.EVENT_ESCAPED));
  if any([events.kind] == c.EVENT_BOUND)
    bound = true;
    break;
  end
end
assert(bound);
[summary, text] = otforce.session_summary(s);
assert(summary.outcome == c.OUTCOME_BOUND && summary.valid == 1 && strcmp(text, 'bound'));
assert(summary.frames_refused == 0 && summary.outcome_s - t0 > 0.5);
after = otforce.session_tick(s, struct('time_s', t, 'buttons', 1, 'stylus_mm', [9 9 0]));
assert(isequal(after.force_N, [0 0 0]) && bitand(after.flags, c.SESSION_BOUND) ~= 0);
otforce.session_finish(s, c.FINISH_TIME_LIMIT);
otforce.session_free(s); otforce.trap_free(trap);
end

function test_session_rules()
c = otforce.constants();
start = [40 40 40];
% No default beam position.
expect_error(@() otforce.session_new(start, struct()), 'otforce:E_INVALID_ARG', 'beam_camera_um is not set');
% A device failure is the outcome, with the device's message; no engage after it.
s = otforce.session_new(start, struct('beam_camera_um', [16 16 41.925]));
for k = 1:3
  otforce.session_detections(s, [80 80 8.75 2], 160, 160, 10 + 0.01 * k);
end
otforce.session_set_goal(s, [-20 -20 1.925]);
otforce.session_engage(s);
otforce.session_tick(s, struct('time_s', 10.04));
otforce.session_set_device_message(s, c.TELEOP_FAULT_STAGE, '/dev/ttyUSB0: unplugged');
out = otforce.session_tick(s, struct('time_s', 10.041, 'stylus_mm', [1 0 0], 'stage_status', -11));
assert(isequal(out.force_N, [0 0 0]));
[summary, text] = otforce.session_summary(s);
assert(summary.outcome == c.OUTCOME_DEVICE_FAILURE && summary.valid == 0);
assert(summary.failed_device == c.TELEOP_FAULT_STAGE && summary.failed_status == -11);
assert(strcmp(text, 'device failure: stage: /dev/ttyUSB0: unplugged'));
expect_error(@() otforce.session_engage(s), 'otforce:E_FAULTED', 'has ended');
% The speed limit of an escape fit; an unconverged one is refused.
fit = struct('converged', 1, 'governor_velocity_um_s', 31.5, 'haptic_damping_Ns_per_mm', 0.004);
s2 = otforce.session_new(start, struct('beam_camera_um', [16 16 41.925]), fit);
fit.converged = 0;
expect_error(@() otforce.session_new(start, struct('beam_camera_um', [16 16 41.925]), fit), ...
             'otforce:E_DOMAIN', 'did not converge');
otforce.session_free(s2);
% The measured trap force: a bead held 0.1 um off the beam is pulled back (1 pN at
% 10 pN/um); a bad mode or gain is refused.
s3 = otforce.session_new(start, struct('beam_camera_um', [16 16 41.925], ...
                                       'feedback_mode', c.FEEDBACK_TRAP, 'feedback_gain_N_per_pN', 0.4));
for k = 0:199
  out = otforce.session_tick(s3, struct('time_s', 20 + 0.001 * k, 'bead_offset_um', [0.1 0 0], ...
                                        'bead_offset_time_s', 20 + 0.001 * k, 'bead_offset_measured', 1));
end
assert(abs(out.trap_force_pN(1) + 1.0) < 0.02);
assert(bitand(out.flags, c.SESSION_TRAP_STALE) == 0);
otforce.session_bead_offset(s3, [0.1 0 0], 20.2);
summary3 = otforce.session_summary(s3);
assert(summary3.bead_offsets == 200 && summary3.filter_delay_s > 0.005);
expect_error(@() otforce.session_set_feedback(s3, 5, 0.4), 'otforce:E_INVALID_ARG', 'feedback mode');
expect_error(@() otforce.session_set_feedback(s3, c.FEEDBACK_BOTH, -1), 'otforce:E_DOMAIN', 'gain');
otforce.session_set_feedback(s3, c.FEEDBACK_BOTH, 1.0);
otforce.session_free(s3);
% A freed session is an error, never a crash.
otforce.session_free(s);
expect_error(@() otforce.session_events(s), 'otforce:bad_argument', 'not an open otforce handle');
end

function test_detector()
% A recorded trace (replay:, one row per read): its channels, ranges and rows exactly.
trace = [tempname() '.csv'];
fid = fopen(trace, 'w');
fprintf(fid, 't_s,x_V,y_V\n0,0.25,-0.5\n0.001,1.5,2.5\n');
fclose(fid);
d = otforce.detector_open(['replay:' trace '?pace=rows'], struct('timeout_s', 1));
info = otforce.detector_info(d);
if ~isequal(info.channels, {'x', 'y'}), error('channels: %s', strjoin(info.channels, ',')); end
close_to(info.range_V, [0.25 1.5; -0.5 2.5], struct('relative', 0, 'absolute', 0), 'range_V');
if info.fault ~= 0, error('a fresh detector is faulted'); end
[volts, sample] = otforce.detector_read(d);
close_to(volts, [0.25 -0.5], struct('relative', 0, 'absolute', 0), 'first row');
if sample.index ~= 0 || sample.channel_count ~= 2 || ~isfinite(sample.time_s), error('first sample'); end
[volts, sample] = otforce.detector_read(d);
close_to(volts, [1.5 2.5], struct('relative', 0, 'absolute', 0), 'second row');
if sample.index ~= 1, error('second index %g', sample.index); end
expect_error(@() otforce.detector_read(d), 'otforce:E_END_OF_STREAM', 'otf_detector_read');
otforce.detector_free(d);
delete(trace);
expect_error(@() otforce.detector_read(d), 'otforce:bad_argument', 'not an open otforce handle');
% The simulated rig's detector: the URI passes through unchanged (three axes here), and the
% volts stay inside the simulated range.
d = otforce.detector_open('sim:?world=octave-detector&axes=3&range_V=5&noise_V=0.01');
info = otforce.detector_info(d);
if ~isequal(info.channels, {'x', 'y', 'z'}), error('sim channels: %s', strjoin(info.channels, ',')); end
close_to(info.range_V, [-5 5; -5 5; -5 5], struct('relative', 0, 'absolute', 0), 'sim range_V');
for k = 1:20
  [volts, sample] = otforce.detector_read(d);
  if numel(volts) ~= 3 || any(~isfinite(volts)) || any(abs(volts) > 5), error('sim volts %s', mat2str(volts)); end
end
otforce.detector_free(d);
% Bad URIs and options are refused with the library's message.
expect_error(@() otforce.detector_open('sim:?world=octave-detector&bogus=1'), 'otforce:E_INVALID_ARG', 'bogus');
expect_error(@() otforce.detector_open('nosuch:thing'), 'otforce:E_INVALID_ARG', 'nosuch');
expect_error(@() otforce.detector_open(42), 'otforce:bad_argument', 'uri must be a character vector');
expect_error(@() otforce.detector_open('sim:', struct('timeout_s', 0)), 'otforce:E_DOMAIN', 'timeout_s');
expect_error(@() otforce.detector_open('sim:', struct('timeout', 1)), 'otforce:bad_argument', 'timeout_s');
% Volts to micrometres: Rd (V - V0), per channel (docs/physics.md section 6).
exact = struct('relative', 0, 'absolute', 1e-15);
close_to(otforce.detector_offset_um([1 2], [0.5 0], [0.5 -0.25]), [0.25 -0.5], exact, 'offset');
close_to(otforce.detector_offset_um([1 2], [], [0.5 0.5]), [0.5 1], exact, 'offset, no zero');
expect_error(@() otforce.detector_offset_um([1 2], [], [0.5 0]), 'otforce:E_INVALID_ARG', 'rd_um_per_V[1]');
expect_error(@() otforce.detector_offset_um([1 NaN], [], [0.5 0.5]), 'otforce:E_INVALID_ARG', 'volts[1]');
expect_error(@() otforce.detector_offset_um([1 2], [0 0 0], [0.5 0.5]), 'otforce:bad_argument', 'one value per channel');
expect_error(@() otforce.detector_offset_um(ones(1, 9), [], ones(1, 9)), 'otforce:bad_argument', '1 to 8 values');
end
