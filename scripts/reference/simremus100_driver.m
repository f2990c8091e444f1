% simremus100_driver.m -- run the MSS toolbox's SIMremus100.m headless in GNU
% Octave and write its logged closed-loop trajectory as CSV (%.17g).
%
% Usage (from any folder):
%   MSS_DIR=/tmp/mss OUT_CSV=out.csv KINEMATICS=euler KEEP_EVERY=4 \
%     octave-cli --norc scripts/reference/simremus100_driver.m
%
%   MSS_DIR     checkout of github.com/cybergalactic/MSS (the unmodified tree)
%   OUT_CSV     file to write
%   KINEMATICS  "euler" (12 states, RK4) or "quaternion" (the dialog's
%               default: 13 states, Euler/exact-exponential steps)
%   KEEP_EVERY  write every k-th logged sample (1 = all)
%
% The toolbox script asks for its control method and kinematics in a modal
% figure (its local function controlMethod) and waits in uiwait(f). This
% driver contains no toolbox code; it defines two command-line functions,
% which take precedence over functions on the load path:
%   uiwait              -- instead of waiting, selects control method 1 and
%                          the requested kinematics radio button, so that the
%                          script's own code reads the choice back;
%   displayVehicleData  -- the script's last call, made from its workspace:
%                          copies the script's logged table simData and time
%                          vector t out of that workspace (evalin 'caller').
% Figures are drawn invisibly with the gnuplot toolkit.

1;  % script file, not a function file

function uiwait(fig)
  choice = getappdata(0, 'simremus100_choice');
  radios = findobj(fig, 'Style', 'radiobutton');
  labels = get(radios, 'String');
  method1 = strncmp(labels, 'Gradient-based depth control and PID pole-placement', 51);
  if nnz(method1) ~= 1
    error('simremus100_driver: control method 1 radio button not found exactly once');
  end
  euler = strcmp(labels, 'Euler angles');
  quat = strcmp(labels, 'Unit quaternions');
  if nnz(euler) ~= 1 || nnz(quat) ~= 1
    error('simremus100_driver: kinematics radio buttons not found');
  end
  methods = ~(euler | quat);
  set(radios(methods), 'Value', 0);
  set(radios(method1), 'Value', 1);
  set(radios(euler), 'Value', double(strcmp(choice, 'euler')));
  set(radios(quat), 'Value', double(strcmp(choice, 'quaternion')));
end

function displayVehicleData(varargin)
  setappdata(0, 'simremus100_simData', evalin('caller', 'simData'));
  setappdata(0, 'simremus100_t', evalin('caller', 't'));
  setappdata(0, 'simremus100_KinematicsFlag', evalin('caller', 'KinematicsFlag'));
  setappdata(0, 'simremus100_ControlFlag', evalin('caller', 'ControlFlag'));
end

function id = git_blob_id(path)
  fid = fopen(path, 'r');
  bytes = fread(fid, Inf, 'uint8=>char')';
  fclose(fid);
  id = hash('sha1', [sprintf('blob %d', numel(bytes)), char(0), bytes]);
end

mss_dir = getenv('MSS_DIR');
out_csv = getenv('OUT_CSV');
kinematics = getenv('KINEMATICS');
keep_every = str2double(getenv('KEEP_EVERY'));
if isempty(mss_dir) || isempty(out_csv) || ~any(strcmp(kinematics, {'euler', 'quaternion'})) ...
    || ~(keep_every >= 1 && keep_every == round(keep_every))
  error('simremus100_driver: set MSS_DIR, OUT_CSV, KINEMATICS (euler|quaternion), KEEP_EVERY (integer >= 1)');
end

% The files whose behaviour the trajectory records (blob ids of commit
% 736a3d128ccd5ecb3736eba231bbf046de7bdafa); refuse to run on other versions.
expected = {
  'CRAFT/AUV/SIMremus100.m',              'e288927e1ebd74e6c7167b2a69bca0953b51d5a5'
  'CRAFT/AUV/models/remus100.m',          '0e57182123c14e2d63643397658ee1035a2247ee'
};
for k = 1:rows(expected)
  got = git_blob_id(fullfile(mss_dir, expected{k, 1}));
  if ~strcmp(got, expected{k, 2})
    error('simremus100_driver: %s has blob %s, expected %s', expected{k, 1}, got, expected{k, 2});
  end
end

graphics_toolkit('gnuplot');
set(0, 'DefaultFigureVisible', 'off');
addpath(genpath(mss_dir));
setappdata(0, 'simremus100_choice', kinematics);

tic;
SIMremus100();
elapsed = toc;

simData = getappdata(0, 'simremus100_simData');
t = getappdata(0, 'simremus100_t')(:);
if getappdata(0, 'simremus100_ControlFlag') ~= 1 ...
    || getappdata(0, 'simremus100_KinematicsFlag') ~= 1 + strcmp(kinematics, 'quaternion')
  error('simremus100_driver: the script did not take the requested options');
end

% simData = [z_d theta_d psi_d r_d Vc betaVc wc ui' x'] (the script's comment)
refs = simData(:, 1:4);
current = simData(:, 5:7);
ui = simData(:, 8:10);
x = simData(:, 11:end);
if strcmp(kinematics, 'euler')
  states = x;                       % u v w p q r x y z phi theta psi
else
  % positions, then the Euler angles from q2euler, as the script converts them for its plots
  euler_angles = zeros(rows(x), 3);
  for i = 1:rows(x)
    [euler_angles(i, 1), euler_angles(i, 2), euler_angles(i, 3)] = q2euler(x(i, 10:13));
  end
  states = [x(:, 1:9), euler_angles];
end

table = [t, states, ui, refs];
if any(~isfinite(table(:))) || any(~isreal(table(:)))
  error('simremus100_driver: non-finite or complex values in the logged data');
end
printf('current columns constant: %d (Vc %.17g, betaVc %.17g, wc %.17g)\n', ...
       all(all(current == current(1, :))), current(1, 1), current(1, 2), current(1, 3));
printf('logged samples %d, simulation wall time %.1f s\n', rows(table), elapsed);

table = table(1:keep_every:end, :);
header = 't,u,v,w,p,q,r,x,y,z,phi,theta,psi,delta_r,delta_s,n,z_d,theta_d,psi_d,r_d';
fid = fopen(out_csv, 'w');
fprintf(fid, '%s\n', header);
fmt = [repmat('%.17g,', 1, columns(table) - 1), '%.17g\n'];
fprintf(fid, fmt, table');
fclose(fid);
printf('wrote %s: %d rows x %d columns\n', out_csv, rows(table), columns(table));
