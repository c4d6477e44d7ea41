function uavsec_write_design(filename, q, p_s, p_u)
% UAVSEC_WRITE_DESIGN  Write a design in the layout `uavsec design import` reads.
%   uavsec_write_design(FILENAME, Q, P_S, P_U) writes the trajectory Q and the slot powers P_S,
%   P_U of a design made in MATLAB or GNU Octave (with CVX, say) to FILENAME:
%     - a MAT file (version 7) when FILENAME ends in .mat: variables q, p_s, p_u;
%     - a CSV file when it ends in .csv: columns x_m,y_m,p_s_w,p_u_w, row 0 the start q[0].
%   Q holds q[0] .. q[N] in metres, as a 2 x (N+1) matrix (one column per point) or (N+1) x 2;
%   P_S and P_U hold the N slot powers in watts (slot n uses q[n]).
%   Then: uavsec design import FILENAME --name LABEL --out design.h5 (see docs/formats.md).
  if nargin ~= 4
    error('uavsec_write_design: expected (filename, q, p_s, p_u)');
  end
  if ~ismatrix(q) || ~any(size(q) == 2)
    error('uavsec_write_design: q must be 2 x (N+1) or (N+1) x 2, not %d x %d', size(q, 1), size(q, 2));
  end
  if size(q, 1) ~= 2
    q = q.';
  end
  n = size(q, 2) - 1;
  p_s = double(p_s(:)).';
  p_u = double(p_u(:)).';
  if numel(p_s) ~= n || numel(p_u) ~= n
    error('uavsec_write_design: q has N+1 = %d points, so p_s and p_u need N = %d values, not %d and %d', ...
          n + 1, n, numel(p_s), numel(p_u));
  end
  q = double(q);
  if ~all(isfinite([q(:); p_s(:); p_u(:)]))
    error('uavsec_write_design: q, p_s and p_u must be finite');
  end
  if numel(filename) >= 4 && strcmpi(filename(end-3:end), '.csv')
    out = fopen(filename, 'w');
    if out < 0
      error('uavsec_write_design: cannot write %s', filename);
    end
    fprintf(out, 'x_m,y_m,p_s_w,p_u_w\n');
    % %.17g: every double reads back exactly.
    fprintf(out, '%.17g,%.17g,,\n', q(1, 1), q(2, 1));
    fprintf(out, '%.17g,%.17g,%.17g,%.17g\n', [q(:, 2:end); p_s; p_u]);
    fclose(out);
  else
    save(filename, 'q', 'p_s', 'p_u', '-v7');
  end
end
