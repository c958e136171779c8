function run_tests(vectors_json)
%RUN_TESTS Octave/MATLAB tests of the +otforce package: the shared test vectors
%   (tests/data/vectors.json, to its 1e-12 relative tolerance), the errors and the
%   handle table. Exits with status 1 on the first failure when run non-interactively.
v = jsondecode(fileread(vectors_json));
tests = {@() test_physics(v), @() test_field(v), @() test_fixture(v), @test_errors, ...
         @test_handles, @test_queries};
names = {'physics vectors', 'field vectors', 'fixture vectors', 'errors', 'handles', 'queries'};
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

function test_queries()
c = otforce.constants();
s = otforce.scene_new();
otforce.add_sphere(s, 1, c.ROLE_ANCHOR, [20 20 1.9], 1.845);
otforce.add_sphere(s, 2, c.ROLE_MOBILE, [35 12 1.9], 1.75);
otforce.set_trapped(s, 2);
otforce.set_pattern(s, 1, [0 180]);
otforce.select_site(s, 1);
otforce.commit(s);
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
